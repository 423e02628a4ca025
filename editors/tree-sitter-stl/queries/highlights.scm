; Highlighting for the stlc `.stl` language.

[
  "model" "state" "input" "init" "step" "region" "formula" "spec" "for" "split" "at" "tau"
] @keyword

[ "in" "box" ] @keyword

(boolean) @constant.builtin

; Temporal operators and their intervals.
(always operator: _ @keyword.operator)
(eventually operator: _ @keyword.operator)
(until operator: _ @keyword.operator)
(once operator: _ @keyword.operator)
(historically operator: _ @keyword.operator)
(since operator: _ @keyword.operator)
(interval) @punctuation.special

[ "!" "not" "&" "and" "/\\" "|" "or" "\\/" "->" "implies" ] @operator
[ "<=" ">=" "<" ">" "=" "+" "-" "*" "/" ] @operator

(number) @number

(model name: (identifier) @type)
(region_definition name: (identifier) @constant)
(formula_definition name: (identifier) @function)
(spec name: (identifier) @module)
(spec model: (identifier) @type)
(split spec: (identifier) @module)
(state_declaration state: (identifier) @variable)
(input_declaration name: (identifier) @variable.parameter)
(primed_name) @variable
(call function: (identifier) @function.builtin)

(identifier) @variable

[ "(" ")" "[" "]" "{" "}" ] @punctuation.bracket
[ "," ";" ":" ] @punctuation.delimiter

(line_comment) @comment
(block_comment) @comment
