/**
 * Tree-sitter grammar of the stlc `.stl` language, for Neovim, Helix, Zed and
 * GitHub code navigation. It follows grammar/stl.lalrpop: the same items, the
 * same precedence tower (loosest first: `->` right-associative, `|`, `&`, `U`,
 * the prefix operators `!`, `G`, `F`, comparisons, `+ -`, `* /`, unary `-`), and
 * the letters G, F, U as names wherever no interval follows.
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

  rules: {
    source_file: ($) => repeat($._item),

    _item: ($) => choice($.model, $.region_definition, $.formula_definition, $.spec, $.split),

    model: ($) => seq('model', field('name', $._name), '{', repeat($._model_declaration), '}'),

    _model_declaration: ($) => choice($.state_declaration, $.input_declaration, $.equation, $.init_declaration),

    state_declaration: ($) => seq('state', commaSep1(field('state', $._name)), ';'),

    input_declaration: ($) => seq('input', field('name', $._name), 'in', $.bounds, ';'),

    equation: ($) => seq(field('state', $.primed_name), '=', field('value', $._expression), ';'),

    init_declaration: ($) => seq('init', commaSep1($.init_value), ';'),

    init_value: ($) => seq(field('state', $._name), '=', field('value', $._expression)),

    region_definition: ($) => seq('region', field('name', $._name), '=', field('body', $._expression), ';'),

    formula_definition: ($) => seq('formula', field('name', $._name), '=', field('body', $._expression), ';'),

    spec: ($) => seq('spec', field('name', $._name), optional(seq('for', field('model', $._name))), '=', field('body', $._expression), ';'),

    split: ($) => seq('split', field('spec', $._name), 'at', commaSep1($.signed_number), optional(seq('tau', commaSep1($.signed_number))), ';'),

    interval: ($) => seq('[', $.signed_number, choice(',', ':'), $.signed_number, ']'),

    bounds: ($) => seq('[', $.signed_number, choice(',', ':'), $.signed_number, ']'),

    signed_number: ($) => seq(optional('-'), $.number),

    _expression: ($) =>
      choice(
        $.implication,
        $.disjunction,
        $.conjunction,
        $.until,
        $.negation,
        $.always,
        $.eventually,
        $.comparison,
        $.arithmetic,
        $.minus,
        $.parenthesized,
        $.box,
        $.boolean,
        $.number,
        $._name,
      ),

    implication: ($) => prec.right(PREC.implies, seq(field('left', $._expression), field('operator', choice('->', 'implies')), field('right', $._expression))),

    disjunction: ($) => prec.left(PREC.or, seq(field('left', $._expression), field('operator', choice('|', 'or', '\\/')), field('right', $._expression))),

    conjunction: ($) => prec.left(PREC.and, seq(field('left', $._expression), field('operator', choice('&', 'and', '/\\')), field('right', $._expression))),

    until: ($) => prec.left(PREC.until, seq(field('left', $._expression), field('operator', choice('U', 'until')), field('interval', $.interval), field('right', $._expression))),

    negation: ($) => prec(PREC.prefix, seq(field('operator', choice('!', 'not')), field('operand', $._expression))),

    always: ($) => prec(PREC.prefix, seq(field('operator', choice('G', 'always')), field('interval', $.interval), field('operand', $._expression))),

    eventually: ($) => prec(PREC.prefix, seq(field('operator', choice('F', 'eventually')), field('interval', $.interval), field('operand', $._expression))),

    comparison: ($) => prec.left(PREC.compare, seq(field('left', $._expression), field('operator', choice('<=', '>=', '<', '>')), field('right', $._expression))),

    arithmetic: ($) =>
      choice(
        prec.left(PREC.sum, seq(field('left', $._expression), field('operator', choice('+', '-')), field('right', $._expression))),
        prec.left(PREC.product, seq(field('left', $._expression), field('operator', choice('*', '/')), field('right', $._expression))),
      ),

    minus: ($) => prec(PREC.negate, seq('-', field('operand', $._expression))),

    parenthesized: ($) => seq('(', $._expression, ')'),

    box: ($) => seq('box', '{', commaSep1($.box_bound), '}'),

    box_bound: ($) => seq(field('state', $._name), 'in', $.bounds),

    boolean: (_) => choice('true', 'false'),

    // G, F and U are names where no interval follows (a state called F, say).
    _name: ($) => choice($.identifier, alias(choice('G', 'F', 'U'), $.identifier)),

    identifier: (_) => /[A-Za-z_][A-Za-z0-9_]*/,

    primed_name: (_) => /[A-Za-z_][A-Za-z0-9_]*'/,

    number: (_) => /[0-9]+(\.[0-9]+)?([eE][+-]?[0-9]+)?/,

    line_comment: (_) => token(seq('//', /[^\n]*/)),

    block_comment: (_) => token(seq('/*', /[^*]*\*+([^/*][^*]*\*+)*/, '/')),
  },
});
