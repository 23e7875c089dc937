" indent/eventgraph.vim: indentation for EventGraph: blocks, brackets, continued statements.
"
" Inside `{ }` one level; inside `( )` and `[ ]` aligned after the bracket when
" text follows it on its line (as in `bell(width_b: ...,` / `width_f: ...`), else
" one level; a closing bracket goes back to its opening line; after a statement's
" `;` the next line starts where that statement started; a statement continued
" on the next line (`maximize at Ee:`, `Es -> E1 predict`) goes one level in.
if exists("b:did_indent")
  finish
endif
let b:did_indent = 1

setlocal autoindent nosmartindent nocindent
setlocal indentexpr=EventGraphIndent(v:lnum)
setlocal indentkeys=0{,0},0),0],!^F,o,O
let b:undo_indent = "setlocal autoindent< smartindent< cindent< indentexpr< indentkeys<"

if exists("*EventGraphIndent")
  finish
endif

" The line with labels and comments blanked out (same length, so columns still
" match the buffer): their brackets and `;` do not count.
function! s:Code(lnum) abort
  let line = getline(a:lnum)
  let line = substitute(line, '"\%([^"\\]\|\\.\)*"', '\=repeat("x", len(submatch(0)))', 'g')
  let line = substitute(line, '/\*.\{-}\*/', '\=repeat(" ", len(submatch(0)))', 'g')
  return substitute(line, '//.*$', '\=repeat(" ", len(submatch(0)))', '')
endfunction

function! s:SkipCommentOrString() abort
  return synIDattr(synID(line('.'), col('.'), 1), 'name') =~? 'comment\|string'
endfunction

" The line of the bracket that the closer at (lnum, col) closes, or 0.
function! s:OpenerLine(lnum, col) abort
  let closer = getline(a:lnum)[a:col - 1]
  let pairs = {'}': ['{', '}'], ')': ['(', ')'], ']': ['\[', '\]']}
  if !has_key(pairs, closer)
    return 0
  endif
  let save = getpos('.')
  call cursor(a:lnum, a:col)
  let [open, close] = pairs[closer]
  let found = searchpair(open, '', close, 'bW', 's:SkipCommentOrString()')
  call setpos('.', save)
  return found > 0 ? found : 0
endfunction

" The first line of the statement that ends on line lnum.
function! s:StatementStart(lnum) abort
  let start = a:lnum
  while 1
    let above = prevnonblank(start - 1)
    if above == 0
      return start
    endif
    let code = s:Code(above)
    if code =~ '^\s*$' || code =~ '[;{}]\s*$'
      return start
    endif
    let start = above
  endwhile
endfunction

function! EventGraphIndent(lnum) abort
  let cur = getline(a:lnum)
  " A closing bracket first on the line: where its opening line starts.
  if cur =~ '^\s*[}\])]'
    let opener = s:OpenerLine(a:lnum, match(cur, '\S') + 1)
    if opener > 0
      return indent(s:StatementStart(opener))
    endif
  endif
  let prev = prevnonblank(a:lnum - 1)
  if prev == 0
    return 0
  endif
  let code = s:Code(prev)
  if code =~ '^\s*$'
    return indent(prev)
  endif
  " Brackets still open at the end of the previous line, and its first closer
  " without an opener on that line.
  let stack = []
  let unmatched = -1
  for i in range(len(code))
    let ch = code[i]
    if ch =~ '[{[(]'
      call add(stack, i)
    elseif ch =~ '[}\])]'
      if empty(stack)
        if unmatched < 0
          let unmatched = i
        endif
      else
        call remove(stack, -1)
      endif
    endif
  endfor
  if !empty(stack)
    let open = stack[-1]
    if code[open] != '{' && strpart(code, open + 1) =~ '\S'
      return strdisplaywidth(strpart(getline(prev), 0, open + 1))
    endif
    let base = code[open] == '{' ? s:StatementStart(prev) : prev
    return indent(base) + shiftwidth()
  endif
  " The previous line closed brackets opened above: continue from their line.
  let base = prev
  if unmatched >= 0
    let opener = s:OpenerLine(prev, unmatched + 1)
    if opener > 0
      let base = opener
    endif
  endif
  if code =~ '[;}]\s*$'
    return indent(s:StatementStart(base))
  endif
  " A statement continued on the next line: one level in from its first line.
  if base == prev && s:StatementStart(prev) == prev
    return indent(prev) + shiftwidth()
  endif
  return indent(base)
endfunction
