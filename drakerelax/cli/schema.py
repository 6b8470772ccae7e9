"""``drakerelax schema``: the scenario file format as JSON Schema (draft 2020-12), for
editors that validate YAML (``# yaml-language-server: $schema=...``)."""

import json


def add_parser(sub):
    schema = sub.add_parser(
        "schema", help="print the scenario file format as JSON Schema (draft 2020-12)"
    )
    schema.set_defaults(func=run)


def run(args):
    from drakerelax.scenario.json_schema import scenario_json_schema

    print(json.dumps(scenario_json_schema(), indent=2))
    return 0
