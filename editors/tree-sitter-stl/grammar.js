/**
 * Tree-sitter grammar of the stlc `.stl` language, for Neovim, Helix, Zed and
 * GitHub code navigation. It follows grammar/stl.lalrpop: the same items, the
 * same precedence tower (loosest first: `->` right-associative, `|`, `&`, `U`,
 * the prefix operators `!`, `G`, `F`, `O`, `H`, comparisons, `+ -`, `* /`, unary
 * `-`), terms as formulas, `abs(e)` calls, and the letters G, F, U, O, H, S as
 * names wherever no interval follows.
 */

const commaSep1 = (rule) => seq(rule, repeat(seq(',', rule)), optional(','));

const PREC = {
  implies: 1,
  or: 2,
  and: 3,
  until: 4,
  prefix: 5,
  compare: 6,
  sum: 7,
  product: 8,
  negate: 9,
};

module.exports = grammar({
  name: 'stl',

  extras: ($) => [/\s/, $.line_comment, $.block_comment],

  word: ($) => $.identifier,

  conflicts: ($) => [[$._operand, $._arith]],

  rules: {
    source_file: ($) => repeat($._item),

    _item: ($) => choice($.model, $.region_definition, $.formula_definition, $.spec, $.split),

    model: ($) => seq('model', field('name', $._name), '{', repeat($._model_declaration), '}'),

    _model_declaration: ($) => choice($.state_declaration, $.input_declaration, $.equation, $.init_declaration, $.step_declaration),

    // `state x, v in [-1, 1];`: each state optionally bounded.
    state_declaration: ($) => seq('state', commaSep1(seq(field('state', $._name), optional(seq('in', field('bounds', $.bounds))))), ';'),

    input_declaration: ($) => seq('input', field('name', $._name), 'in', $.bounds, ';'),

    equation: ($) => seq(field('state', $.primed_name), '=', field('value', $._arith), ';'),

    init_declaration: ($) => seq('init', commaSep1($.init_value), ';'),

    init_value: ($) => seq(field('state', $._name), '=', field('value', $._arith)),

    step_declaration: ($) => seq('step', field('seconds', $.signed_number), ';'),

    region_definition: ($) => seq('region', field('name', $._name), '=', field('body', $._formula), ';'),

    formula_definition: ($) => seq('formula', field('name', $._name), '=', field('body', $._formula), ';'),

    spec: ($) => seq('spec', field('name', $._name), optional(seq('for', field('model', $._name))), '=', field('body', $._formula), ';'),

    split: ($) => seq('split', field('spec', $._name), 'at', commaSep1($.signed_number), optional(seq('tau', commaSep1($.signed_number))), ';'),

    interval: ($) => seq('[', $.signed_number, choice(',', ':'), $.signed_number, ']'),

    bounds: ($) => seq('[', $.signed_number, choice(',', ':'), $.signed_number, ']'),

    signed_number: ($) => seq(optional('-'), $.number),

    // Formulas and arithmetic are sorted as stlc's parser sorts them: a term is
    // a formula too (`G[0,5] x - 1`), a formula is never arithmetic
    // (`(x > 1) + 2` is an error here too). A name or a parenthesised
    // expression may be either until what follows decides (GLR conflicts).
    _formula: ($) => choice($.implication, $.disjunction, $.conjunction, $.until, $.since, $._operand),

    _arith: ($) => choice($.arithmetic, $.minus, $.number, $.call, $._name, alias($.parenthesized_arith, $.parenthesized)),

    implication: ($) => prec.right(PREC.implies, seq(field('left', $._formula), field('operator', choice('->', 'implies')), field('right', $._formula))),

    disjunction: ($) => prec.left(PREC.or, seq(field('left', $._formula), field('operator', choice('|', 'or', '\\/')), field('right', $._formula))),

    conjunction: ($) => prec.left(PREC.and, seq(field('left', $._formula), field('operator', choice('&', 'and', '/\\')), field('right', $._formula))),

    // `U` and `S` do not chain (as in stlc's parser): their operands bind tighter.
    until: ($) => prec(PREC.until, seq(field('left', $._operand), field('operator', choice('U', 'until')), field('interval', $.interval), field('right', $._operand))),

    since: ($) => prec(PREC.until, seq(field('left', $._operand), field('operator', choice('S', 'since')), field('interval', $.interval), field('right', $._operand))),

    _operand: ($) => choice($.negation, $.always, $.eventually, $.once, $.historically, $.comparison, $.box, $.boolean, $._name, $.parenthesized, $.arithmetic, $.minus, $.number, $.call),

    negation: ($) => prec(PREC.prefix, seq(field('operator', choice('!', 'not')), field('operand', $._formula))),

    always: ($) => prec(PREC.prefix, seq(field('operator', choice('G', 'always')), field('interval', $.interval), field('operand', $._formula))),

    eventually: ($) => prec(PREC.prefix, seq(field('operator', choice('F', 'eventually')), field('interval', $.interval), field('operand', $._formula))),

    once: ($) => prec(PREC.prefix, seq(field('operator', choice('O', 'once')), field('interval', $.interval), field('operand', $._formula))),

    historically: ($) => prec(PREC.prefix, seq(field('operator', choice('H', 'historically')), field('interval', $.interval), field('operand', $._formula))),

    comparison: ($) => prec.left(PREC.compare, seq(field('left', $._arith), field('operator', choice('<=', '>=', '<', '>')), field('right', $._arith))),

    arithmetic: ($) =>
      choice(
        prec.left(PREC.sum, seq(field('left', $._arith), field('operator', choice('+', '-')), field('right', $._arith))),
        prec.left(PREC.product, seq(field('left', $._arith), field('operator', choice('*', '/')), field('right', $._arith))),
      ),

    minus: ($) => prec(PREC.negate, seq('-', field('operand', $._arith))),

    // `abs(e)`: a name right before `(` is a function (stlc knows `abs`).
    call: ($) => seq(field('function', $.identifier), '(', commaSep1(field('argument', $._arith)), ')'),

    parenthesized: ($) => seq('(', $._formula, ')'),

    parenthesized_arith: ($) => seq('(', $._arith, ')'),

    box: ($) => seq('box', '{', commaSep1($.box_bound), '}'),

    box_bound: ($) => seq(field('state', $._name), 'in', $.bounds),

    boolean: (_) => choice('true', 'false'),

    // The operator letters are names where no interval follows (a state called F, say).
    _name: ($) => choice($.identifier, alias(choice('G', 'F', 'U', 'O', 'H', 'S'), $.identifier)),

    identifier: (_) => /[A-Za-z_][A-Za-z0-9_]*/,

    primed_name: (_) => /[A-Za-z_][A-Za-z0-9_]*'/,

    number: (_) => /[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?/,

    line_comment: (_) => token(seq('//', /[^\n]*/)),

    block_comment: (_) => token(seq('/*', /[^*]*\*+([^/*][^*]*\*+)*/, '/')),
  },
});
