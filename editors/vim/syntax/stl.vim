" Vim syntax file for stlc's .stl language.
if exists("b:current_syntax")
  finish
endif

syn keyword stlDecl model state input init step region formula spec split for at tau
syn keyword stlKeyword in box
syn keyword stlConstant true false
syn keyword stlWordOp not and or implies always eventually until once historically since
" G, F and U are operators only before an interval.
syn match stlTemporal "\<[GFUOHS]\ze\s*\["
syn match stlNumber "\<\d\+\(\.\d\+\)\=\([eE][+-]\=\d\+\)\=\>"
syn match stlOperator "->\|/\\\|\\/\|<=\|>=\|[!&|<>=+*/-]"
syn match stlPrimed "\<\h\w*'"
" abs is a function only before `(`; elsewhere it is a name.
syn match stlFunction "\<abs\ze\s*("
syn region stlComment start="/\*" end="\*/"
syn match stlComment "//.*$"

hi def link stlDecl Statement
hi def link stlKeyword Keyword
hi def link stlConstant Boolean
hi def link stlWordOp Operator
hi def link stlTemporal Operator
hi def link stlNumber Number
hi def link stlOperator Operator
hi def link stlPrimed Identifier
hi def link stlFunction Function
hi def link stlComment Comment

let b:current_syntax = "stl"
