" indent/eventgraph.vim: indentation for EventGraph, as `egc fmt` lays files out.
"
" Statements start at the left margin, the entries of `world { }`, `robot { }` and
" `learn { }` one level in, and a closing bracket first on its line where its
" opening line's statement starts. Inside `( )` and `[ ]` a line is aligned after
" the bracket when text follows it on its line (as in `bell(width_b: ...,` /
" `width_f: ...`, or a link's `(mass: 2.1,` / `shape: ...`), else one level in from
" the bracket's line. A statement continued on the next line (`Es -> E1 predict`)
" goes one level in from its first line. The terms of a broken objective line up
" one level in, after their `+` or `-`:
"
"     maximize at Ea:
"         10 * com.z
"       + 10 * min(clearance, 0.3);
"
" Comments take the indentation of the code they sit in, except the continued
" lines of a `/* */` comment: `egc fmt` writes those as they are, so they keep
" their indentation. A line that a line comment broke (`egc fmt` breaks there, and
" only there, inside an expression) continues where `egc fmt` continues it: one
" level in from the statement, or at the arguments' column of a control node and
" at the properties' column of a robot's link or joint.
if exists("b:did_indent")
  finish
endif
let b:did_indent = 1

setlocal autoindent nosmartindent nocindent
setlocal indentexpr=EventGraphIndent(v:lnum)
setlocal indentkeys=0{,0},0),0],0+,0-,!^F,o,O
let b:undo_indent = "setlocal autoindent< smartindent< cindent< indentexpr< indentkeys<"

if exists("*EventGraphIndent")
  finish
endif

" Line lnum read from its start, which is inside a block comment if in_comment:
" [the line with strings turned to `x` and comments to blanks (same length, so
" columns still match the buffer: their brackets and `;` do not count), whether it
" ends inside a block comment, whether it ends with a line comment]. As the
" scanner of egc: block comments do not nest, a string ends at its line's end.
function! s:Lex(lnum, in_comment) abort
  let line = getline(a:lnum)
  let n = len(line)
  let code = ''
  let i = 0
  let in_comment = a:in_comment
  while i < n
    if in_comment
      let e = stridx(line, '*/', i)
      let stop = e < 0 ? n : e + 2
      let code .= repeat(' ', stop - i)
      let i = stop
      let in_comment = e < 0
      continue
    endif
    let j = match(line, '["/]', i)
    if j < 0
      let code .= strpart(line, i)
      break
    endif
    let code .= strpart(line, i, j - i)
    let i = j
    if line[i] == '"'
      let stop = matchend(line, '^"\%([^"\\]\|\\.\?\)*"\?', i)
      let code .= repeat('x', stop - i)
      let i = stop
    elseif line[i + 1] == '/'
      return [code . repeat(' ', n - i), 0, 1]
    elseif line[i + 1] == '*'
      let code .= '  '
      let i += 2
      let in_comment = 1
    else
      let code .= '/'
      let i += 1
    endif
  endwhile
  return [code, in_comment, 0]
endfunction

" Whether lines start inside a block comment, read once per indented line: only a
" line holding `/*` or `*/` can enter or leave one, and most such lines end inside
" or outside one whatever they start in, so the lines above are read back only to
" the nearest of those. s:marks: [line, whether it ends inside a block comment] for
" the lines holding `/*` or `*/` from s:top down to the indented line.
function! s:Prepare(lnum) abort
  let s:lexed = {}
  let s:marks = []
  let s:top = a:lnum
  let s:exhausted = 0
  call s:MarkAbove()
endfunction

" Extends s:marks upwards to the next line above s:top whose end does not depend
" on its start (or to the first line).
function! s:MarkAbove() abort
  let save = getpos('.')
  call cursor(s:top, 1)
  let found = []
  while 1
    if search('/\*\|\*/', 'bW') == 0
      let s:exhausted = 1
      break
    endif
    let l = line('.')
    call insert(found, [l, 0])
    let s:top = l
    if s:Lex(l, 0)[1] == s:Lex(l, 1)[1]
      break
    endif
    call cursor(l, 1)
  endwhile
  call setpos('.', save)
  let in_comment = 0
  for mark in found
    let in_comment = s:Lex(mark[0], in_comment)[1]
    let mark[1] = in_comment
  endfor
  let s:marks = found + s:marks
endfunction

" Whether line lnum (not below the indented line) starts inside a block comment.
function! s:InComment(lnum) abort
  while !s:exhausted && s:top >= a:lnum
    call s:MarkAbove()
  endwhile
  for i in range(len(s:marks) - 1, 0, -1)
    if s:marks[i][0] < a:lnum
      return s:marks[i][1]
    endif
  endfor
  return 0
endfunction

" s:Lex() of line lnum (not below the indented line) from its actual start.
function! s:Read(lnum) abort
  if !has_key(s:lexed, a:lnum)
    let s:lexed[a:lnum] = s:Lex(a:lnum, s:InComment(a:lnum))
  endif
  return s:lexed[a:lnum]
endfunction

function! s:Code(lnum) abort
  return s:Read(a:lnum)[0]
endfunction

function! s:IsCode(lnum) abort
  return s:Code(a:lnum) =~ '\S'
endfunction

" The nearest line above lnum with code on it (not blank, not only comments), or 0.
function! s:PrevCode(lnum) abort
  let l = prevnonblank(a:lnum - 1)
  while l > 0 && !s:IsCode(l)
    let l = prevnonblank(l - 1)
  endwhile
  return l
endfunction

" searchpair() skips brackets that are not code.
function! s:NotCode() abort
  return s:Code(line('.'))[col('.') - 1] !~ '[][(){}]'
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
  let found = searchpair(open, '', close, 'bW', 's:NotCode()')
  call setpos('.', save)
  return found > 0 ? found : 0
endfunction

" The first code line of the statement that code line lnum belongs to: the line
" after the last one above that ends with `;`, `{` or `}`.
function! s:StatementStart(lnum) abort
  let start = a:lnum
  let above = s:PrevCode(a:lnum)
  while above > 0 && s:Code(above) !~ '[;{}]\s*$'
    let start = above
    let above = s:PrevCode(above)
  endwhile
  return start
endfunction

" The brackets still open at the end of code line last, opened since code line
" first: a list of [line, byte index, bracket], innermost last.
function! s:OpenBrackets(first, last) abort
  let stack = []
  for l in range(a:first, a:last)
    let code = s:Code(l)
    for i in range(len(code))
      let ch = code[i]
      if ch =~ '[{[(]'
        call add(stack, [l, i, ch])
      elseif ch =~ '[}\])]' && !empty(stack)
        call remove(stack, -1)
      endif
    endfor
  endfor
  return stack
endfunction

" Where the lines inside the bracket [line, index, char] go: after it when text
" follows it on its line, else one level in from that line (from its statement's
" first line for `{`).
function! s:Inside(bracket) abort
  let [l, i, ch] = a:bracket
  if ch == '{'
    return indent(s:StatementStart(l)) + shiftwidth()
  endif
  if strpart(s:Code(l), i + 1) =~ '\S'
    return strdisplaywidth(strpart(getline(l), 0, i + 1))
  endif
  return indent(l) + shiftwidth()
endfunction

function! EventGraphIndent(lnum) abort
  call s:Prepare(a:lnum)
  " The continued lines of a block comment: `egc fmt` keeps them as written.
  if s:InComment(a:lnum)
    return -1
  endif
  let cur = s:Code(a:lnum)
  " A closing bracket first on the line: where its opening line's statement starts.
  if cur =~ '^\s*[}\])]'
    let opener = s:OpenerLine(a:lnum, match(cur, '\S') + 1)
    if opener > 0
      return indent(s:StatementStart(opener))
    endif
  endif
  let prev = s:PrevCode(a:lnum)
  if prev == 0
    return 0
  endif
  let lexed = s:Read(prev)
  let [code, line_comment] = [lexed[0], lexed[2]]
  let start = s:StatementStart(prev)
  " After a statement or a block: the next one starts where that one started.
  if code =~ '[;}]\s*$'
    return indent(start)
  endif
  let open = s:OpenBrackets(start, prev)
  if !empty(open) && open[-1][2] == '{'
    return s:Inside(open[-1])
  endif
  let level = indent(start) + shiftwidth()
  if !empty(open)
    if !line_comment
      return s:Inside(open[-1])
    endif
    " Broken by a line comment: `egc fmt` goes on at its arguments' column in a
    " control node and at its properties' column in a robot's link or joint, else
    " one level in from the statement.
    let listed = s:Code(start) =~ '^\s*\%(control\|link\|joint\)\s\+\h'
    return listed ? s:Inside(open[0]) : level
  endif
  " The objective: the first term one level in; the later ones, and the comments
  " between terms, two columns less so that the terms after `+ ` line up.
  if s:Code(start) =~ '^\s*maximize\>'
        \ && !(prev == start && code =~ ':\s*$')
        \ && (cur =~ '^\s*[-+]' || (cur !~ '\S' && getline(a:lnum) =~ '\S'))
    return level - 2
  endif
  return level
endfunction
