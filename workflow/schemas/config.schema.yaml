$schema: "https://json-schema.org/draft/2020-12/schema"
description: An RP2B-24 experiment (config/*.yaml). Names (planners, maps) are checked against the registry and the maps after this schema; planner names in any case and the aliases astar, a_star, rrtstar, rrt_star are replaced by the registered names. A key left out takes its value from rp2b/data/experiment_defaults.yaml.
type: object
additionalProperties: false
required: [experiment, planners, maps, runs, budget_scale]
definitions:
  names:
    oneOf:
      - const: all
      - type: array
        items: {type: string}
        minItems: 1
properties:
  experiment:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
    description: name of the experiment; results go to results/<experiment>/
  description: {type: string}
  planners: {$ref: "#/definitions/names", description: "'all' (every planner registered for the main study) or a list of registered names (any case, or an alias such as astar)"}
  exclude_planners: {type: array, items: {type: string}, description: "planners left out of 'all' (none of the project's configs needs one)"}
  maps: {$ref: "#/definitions/names", description: "'all' or a list of map ids"}
  maps_file: {type: string, description: "optional JSON/YAML file of user maps (same schema as the built-in ones)"}
  runs: {type: integer, minimum: 1, description: "runs (seeds) per planner and map"}
  base_seed: {type: integer, minimum: 0}
  budget_scale: {type: number, exclusiveMinimum: 0, maximum: 10, description: "fraction of MaxFEs = 10000 * max(nobst, 1)"}
  maps_per_job:
    description: "maps per pipeline job (amortises start-up): a number, or {default: N, FAMILY or PLANNER: N}"
    oneOf:
      - {type: integer, minimum: 1}
      - type: object
        additionalProperties: {type: integer, minimum: 1}
  plugins: {type: array, items: {type: string}, description: "extra Python modules that register planners"}
  reference_archive:
    description: "an archive of an earlier experiment's runs (python -m rp2b archive make): the jobs whose configuration, code and software match it take their runs from it, the others run (docs/architecture.md, the run archive). A folder, or {path: FOLDER, only: [PLANNER, ...] (every other job must come from the archive), any_cpu: true (take runs made on another kind of CPU)}"
    oneOf:
      - {type: string}
      - type: object
        additionalProperties: false
        required: [path]
        properties:
          path: {type: string}
          only:
            oneOf:
              - {type: array, items: {type: string}}
              - {type: string}
          any_cpu: {type: boolean}
  cost:
    type: object
    additionalProperties: false
    properties:
      spline_points: {type: integer, minimum: 2}
      beta: {type: number, minimum: 0}
      violation_mode: {enum: [sum, mean]}
      charge_reward_queries: {type: boolean}
  planner_settings:
    type: object
    description: "per-planner overrides of the Table 1 defaults: {PLANNER: {setting: value}}"
    additionalProperties: {type: object}
  studies:
    type: object
    additionalProperties: false
    properties:
      sensitivity:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean}
          planner: {type: string}
          maps: {$ref: "#/definitions/names"}
          runs: {type: integer, minimum: 1}
          maps_per_job: {type: integer, minimum: 1}
          p_rl_init: {type: array, items: {type: number, minimum: 0, maximum: 1}, minItems: 1}
          p_rl_min: {type: array, items: {type: number, minimum: 0, maximum: 1}, minItems: 1}
      warm_start:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean}
          planner:
            description: "a planner, or a list (default: QSMODE and DQSMODE, the paper's Section 6.2)"
            oneOf:
              - {type: string}
              - {type: array, items: {type: string}, minItems: 1}
          maps: {$ref: "#/definitions/names"}
          runs: {type: integer, minimum: 1}
          maps_per_job: {type: integer, minimum: 1}
      fidelity:
        type: object
        additionalProperties: false
        description: "the fidelity readings of docs/fidelity.md (registered variants) on the main study's maps and seeds, each put in its planner's place in a suite's ranking"
        properties:
          enabled: {type: boolean}
          suite:
            description: "the suite(s) whose ranking they enter (metaheuristics, classical); each takes the readings of its planners"
            oneOf:
              - {type: string}
              - {type: array, items: {type: string}, minItems: 1}
          readings:
            description: "'paper-like' (the readings of the paper-like combination), 'all', or a list of registered variants"
            oneOf:
              - enum: [paper-like, all]
              - type: array
                items: {type: string}
                minItems: 1
      rl:
        type: object
        additionalProperties: false
        description: "what the RL part adds: configurations of MODE/QSMODE/DQSMODE on common seeds (studies/study_rl.md)"
        properties:
          enabled: {type: boolean}
          maps: {$ref: "#/definitions/names"}
          runs: {type: integer, minimum: 1}
          maps_per_job: {type: integer, minimum: 1}
          reference: {type: string, description: "the configuration the others are tested against (MODE)"}
          figure_maps: {type: array, items: {type: string}, description: "maps of the convergence figure"}
          configurations:
            type: array
            minItems: 2
            items: {type: string}
            description: "registered planners and variants (python -m rp2b planners; the study's default: its headline planners and single-setting ablations)"
          ablations:
            type: object
            additionalProperties: false
            description: "maps and runs of the single-setting ablations (a subset of the study's maps, the first of its runs; default: the study's)"
            properties:
              maps: {$ref: "#/definitions/names"}
              runs: {type: integer, minimum: 1}
  suites:
    type: object
    description: "comparison suites of the statistics (see docs/statistics.md); a suite's 'families' adds every main-study planner of those families to its 'algorithms'; null removes a default suite"
    properties:
      options:
        type: object
        description: "options of the statistics (stats/suites.py DEFAULT_OPTIONS)"
        properties:
          tie_tolerance: {type: number, minimum: 0, description: "options.tie_tolerance must be a finite number >= 0"}
          tie_decimals:
            description: "options.tie_decimals must be null or an integer >= 0"
            oneOf:
              - type: "null"
              - {type: integer, minimum: 0}
  report:
    type: object
    properties:
      violin_exclude: {type: array, items: {type: string}}
      convergence_top: {type: integer, minimum: 1}
