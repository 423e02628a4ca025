; Scopes, definitions and references: one file-wide namespace of models,
; regions, formulas and specs; a model's states and inputs.

(source_file) @local.scope
(model) @local.scope

(model name: (identifier) @local.definition)
(region_definition name: (identifier) @local.definition)
(formula_definition name: (identifier) @local.definition)
(spec name: (identifier) @local.definition)
(state_declaration state: (identifier) @local.definition)
(input_declaration name: (identifier) @local.definition)

(identifier) @local.reference
