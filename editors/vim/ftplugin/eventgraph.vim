" ftplugin/eventgraph.vim: comments and indentation settings for EventGraph.
if exists("b:did_ftplugin")
  finish
endif
let b:did_ftplugin = 1

setlocal commentstring=//\ %s
" `//` line comments; `/* */` block comments with ` * ` on continued lines.
setlocal comments=s1:/*,mb:*,ex:*/,://
" Auto-wrap comments, insert the leader on <Enter> and `o`, join comments sensibly.
setlocal formatoptions-=t formatoptions+=croqlj
" Node names such as `C11` and keys such as `drop_height` are whole words.
setlocal iskeyword=@,48-57,_
" Four-space indentation, as in the language reference.
setlocal shiftwidth=4 softtabstop=4 expandtab

let b:undo_ftplugin = "setlocal commentstring< comments< formatoptions< iskeyword<"
      \ . " shiftwidth< softtabstop< expandtab<"
