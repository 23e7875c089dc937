" syntax/eventgraph.vim: highlighting for EventGraph (.egraph) files.
"
" The same token classes as the VS Code grammar (editors/vscode/syntaxes). The
" keyword lists follow grammar/eventgraph.pest; tests/editor_grammars.rs checks
" that every keyword of the grammar appears here.
if exists("b:current_syntax")
  finish
endif
let s:cpo_save = &cpo
set cpo&vim

syn case match
syn iskeyword @,48-57,_

" Statements, each naming what it declares.
syn keyword egDeclaration world nextgroup=egWorldName skipwhite skipnl
syn keyword egDeclaration robot nextgroup=egRobotName skipwhite skipnl
syn keyword egDeclaration port nextgroup=egPortName skipwhite skipnl
syn keyword egDeclaration start event end nextgroup=egEventName skipwhite skipnl
syn keyword egDeclaration control nextgroup=egControlName skipwhite skipnl
syn match egWorldName contained "\h\w*" nextgroup=egWorldBlock skipwhite skipnl
syn match egRobotName contained "\h\w*" nextgroup=egRobotBlock skipwhite skipnl
syn match egPortName contained "\h\w*"
syn match egEventName contained "\h\w*"
syn match egControlName contained "\h\w*"

" Other keywords. `on PORT` and `at EVENT` name what they refer to; `learn` is a
" match, not a keyword, so that `learn {` (the settings block) can win over it.
syn keyword egKeyword when by predict in maximize from
" Loops: words of their own only in an edge (`repeat A -> B after T until E or 3 laps`).
syn keyword egKeyword repeat after until or laps lap
" `stop when COND;` and `maximize at stop:`.
syn match egKeyword "\<stop\ze\_s*\%(when\>\|:\)"
syn match egKeyword "\%(\<until\|\<or\)\_s\+\zsduration\>"
syn keyword egOn on nextgroup=egPortRef skipwhite skipnl
syn keyword egAt at nextgroup=egEventRef skipwhite skipnl
syn match egPortRef contained "\h\w*"
syn match egEventRef contained "\h\w*"
syn match egKeyword "\<learn\>"
syn match egLearnKeyword "\<learn\ze\_s*{" nextgroup=egLearnBlock skipwhite skipnl
syn keyword egBoolean true false
syn keyword egOff off

" Built-in functions, constants and the primitive.
syn keyword egBuiltin sqrt abs sin cos tan exp ln min max clamp norm contact
syn keyword egBuiltin ever always max_ever min_ever if
syn keyword egConstant pi g
syn keyword egPrimitive bell servo

" Numbers: 0.1, .5, 5e-3, 1.5E+2.
syn match egNumber "\%(\w\|\.\)\@<!\%(\d\+\%(\.\d\+\)\=\|\.\d\+\)\%([eE][+-]\=\d\+\)\=\>"

" Operators (longest first).
syn match egOperator "->\|||\|&&\|==\|!=\|<=\|>=\|[<>+\-*/^!=]"

" Links and joints by name (contact(L3), port u1 -> J1), then the state names
" (model.md's Q), then control points; later definitions win at the same column.
syn match egRobotPart "\<[LJ]\d\+\>"
syn keyword egState t height top clearance
syn match egState "\<L\d\+\.\%([xyz]\|v[xyz]\|w[xyz]\|R[1-3][1-3]\)\>"
syn match egState "\<J\d\+\.\%(q\|dq\|u\)\>"
syn match egState "\<tramp\.\%(z\|vz\)\>"
syn match egState "\<com\.\%([xyz]\|v[xyz]\)\>"
syn match egState "\<mom\.w[xyz]\>"
" Any robot's links and joints by their names: torso.R33, hip.dq, arm.pitch.
syn match egState "\%(\.\)\@<!\<\%(\%(tramp\|com\|mom\)\.\)\@!\h\w*\.\%([xyz]\|v[xyz]\|w[xyz]\|R[1-3][1-3]\|pitch\|q\|dq\|u\)\>"
syn match egPoint "\<\h\w*\.\%(start\|peak\|end\)\>" contains=egPointSuffix
syn match egPointSuffix contained "\.\%(start\|peak\|end\)\>"

" A primitive other than `bell`: the name after a control's `=` (top level only,
" so not `dt = sqrt(2)` in a world block); its arguments: `bell(width_b: ...)`.
syn match egPrimitiveName "\%(\%(^\|[^=!<>]\)=\s*\)\@<=\h\w*\ze\s*("
syn match egArgName "\<\h\w*\ze\s*:"

" world NAME { KEY = EXPR; ... }, robot NAME { ... } and learn { KEY = VALUE; ... }:
" the key is the (dotted) name before a lone `=`.
syn cluster egExpr contains=egLineComment,egBlockComment,egString,egKeyword,egBoolean,egOff,egBuiltin,egConstant,egPrimitive,egNumber,egOperator,egRobotPart,egState,egPoint
" A statement keyword first on a line ends a block that is missing its `}`.
syn region egWorldBlock contained matchgroup=egBrace start="{" end="}" end="^\ze\s*\%(world\|robot\|port\|start\|event\|end\|control\|maximize\|learn\)\>" contains=@egExpr,egWorldKey
syn region egRobotBlock contained matchgroup=egBrace start="{" end="}" end="^\ze\s*\%(world\|robot\|port\|start\|event\|end\|control\|maximize\|learn\)\>" contains=@egExpr,egWorldKey,egEntryKeyword,egLinkRef,egPropertyName,egShape,egAt
syn region egLearnBlock contained matchgroup=egBrace start="{" end="}" end="^\ze\s*\%(world\|robot\|port\|start\|event\|end\|control\|maximize\|learn\)\>" contains=@egExpr,egLearnKey,egLearnWord
syn match egWorldKey contained "\<\h\w*\%(\.\h\w*\)*\ze\s*=\%(=\)\@!"
syn match egLearnKey contained "\<\h\w*\ze\s*=\%(=\)\@!"
" In a robot block: `link NAME "LABEL" (PROPERTY: VALUE, ...);` and `joint NAME
" "LABEL": PARENT -> CHILD (...);` (`link` and `joint` are keywords only there), the
" shapes of `shape: cylinder(0.05, 0.7) at [0, 0, -0.35]`.
syn match egEntryKeyword contained "\<link\ze\s\+\h" nextgroup=egLinkName skipwhite
syn match egEntryKeyword contained "\<joint\ze\s\+\h" nextgroup=egJointName skipwhite
syn match egLinkName contained "\h\w*"
syn match egJointName contained "\h\w*"
syn match egLinkRef contained "\%(:\s*\)\@<=\h\w*\ze\s*->"
syn match egLinkRef contained "\%(->\s*\)\@<=\h\w*"
syn match egPropertyName contained "\<\h\w*\ze\s*:"
syn match egShape contained "\<\%(sphere\|cylinder\|capsule\|box\)\ze\s*("
" A bare hyphenated word value: `optimizer = mgg-spx;`.
syn match egLearnWord contained "\<\h\w*\%(-\h\w*\)\+\ze\s*;"

" Comments and labels, last: at the same column they win over `/` and `*`.
syn keyword egTodo contained TODO FIXME XXX NOTE
syn match egLineComment "//.*$" contains=egTodo,@Spell
syn region egBlockComment start="/\*" end="\*/" contains=egTodo,@Spell
syn match egEscapeError contained "\\."
syn match egEscape contained +\\["\\nt]+
syn region egString start=+"+ skip=+\\.+ end=+"+ end=+$+ contains=egEscape,egEscapeError

hi def link egTodo Todo
hi def link egLineComment Comment
hi def link egBlockComment Comment
hi def link egString String
hi def link egEscape SpecialChar
hi def link egEscapeError Error
hi def link egDeclaration Structure
hi def link egWorldName Function
hi def link egRobotName Function
hi def link egLinkName Function
hi def link egJointName Function
hi def link egEntryKeyword Structure
hi def link egLinkRef Identifier
hi def link egPropertyName Identifier
hi def link egShape Function
hi def link egPortName Function
hi def link egEventName Function
hi def link egControlName Function
hi def link egKeyword Keyword
hi def link egOn Keyword
hi def link egAt Keyword
hi def link egLearnKeyword Keyword
hi def link egBoolean Boolean
hi def link egOff Constant
hi def link egBuiltin Function
hi def link egConstant Constant
hi def link egPrimitive Special
hi def link egPrimitiveName Function
hi def link egNumber Number
hi def link egOperator Operator
hi def link egRobotPart Identifier
hi def link egState Identifier
hi def link egPointSuffix Label
hi def link egArgName Identifier
hi def link egWorldKey Tag
hi def link egLearnKey Tag
hi def link egLearnWord Constant

let b:current_syntax = "eventgraph"
let &cpo = s:cpo_save
unlet s:cpo_save
