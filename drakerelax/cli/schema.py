"""``drakerelax schema``: the scenario file format as JSON Schema (draft 2020-12), for
editors that validate YAML (``# yaml-language-server: $schema=...``).

It prints the bundled ``scenario.schema.json`` (package ``drakerelax.models``), which
:mod:`drakerelax.scenario.json_schema` generates from the scenario dataclasses (a test
checks that the two agree), so the command imports no Drake.
"""

import sys
from importlib import resources


def add_parser(sub):
    schema = sub.add_parser(
        "schema", help="print the scenario file format as JSON Schema (draft 2020-12)"
    )
    schema.set_defaults(func=run)


def run(args):
    sys.stdout.write(resources.files("drakerelax.models").joinpath(SCHEMA_FILE).read_text())
    return 0


#: The schema's file name in the package ``drakerelax.models``.
SCHEMA_FILE = "scenario.schema.json"
