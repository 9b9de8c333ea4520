"""Decode a raw ASTERIX file with libasterix (an independent, pure-Python decoder) and print
one JSON object per record: {"cat": N, "items": {"040": {"RHO": 12.5, ...}, ...}}.

Quantities are printed in libasterix's units (those of the specification: NM, deg, s, FL,
ft, kt ...); tables, raw and integer fields as integers; strings as strings.
Editions: CAT021 2.6, CAT034 1.29, CAT048 1.31, CAT062 1.20 (the ones survfuse writes).
"""
import json
import sys

from asterix.base import (
    Bits, RawDatablock, Element, Group, Extended, Repetitive, Explicit, Compound,
    NonSpare, Item, Spare, RuleVariationContextFree, RuleVariationDependent,
    RuleContentContextFree, ContentQuantity, ContentString, ContentInteger,
)
import asterix.generated as gen

SPECS = {21: gen.Cat_021_2_6, 34: gen.Cat_034_1_29, 48: gen.Cat_048_1_31, 62: gen.Cat_062_1_20}


def element(e):
    rule = e._get_rule()
    if isinstance(rule, RuleContentContextFree):
        c = rule._get_content()
        if isinstance(c, ContentQuantity):
            return c._as_quantity()
        if isinstance(c, ContentString):
            return c.as_string()
        if isinstance(c, ContentInteger):
            return c.as_integer()
    return e.as_uint()


def variation(v):
    if isinstance(v, Element):
        return element(v)
    if isinstance(v, Group):
        return {i.arg.cv_name: rule(i.arg.arg) for i in v.arg if isinstance(i, Item)}
    if isinstance(v, Extended):
        out = {}
        for group in v.arg:
            for i in group:
                if isinstance(i, Item):
                    out[i.arg.cv_name] = rule(i.arg.arg)
        out["_extents"] = len(v.arg)
        return out
    if isinstance(v, Repetitive):
        return [variation(x) for x in v.arg]
    if isinstance(v, Explicit):
        return v.get_bytes().hex()
    if isinstance(v, Compound):
        return {k: rule(ns.arg) for k, ns in v.arg.items()}
    raise TypeError(type(v))


def rule(rv):
    if isinstance(rv, RuleVariationContextFree):
        return variation(rv.arg)
    if isinstance(rv, RuleVariationDependent):
        return rv.bs.to_uinteger()
    raise TypeError(type(rv))


def main(path):
    data = open(path, "rb").read()
    out = sys.stdout
    pos = 0
    # libasterix's RawDatablock.parse recurses once per block: frame the file here, one
    # block at a time
    while pos < len(data):
        n = int.from_bytes(data[pos + 1:pos + 3], "big")
        blocks = RawDatablock.parse(Bits.from_bytes(data[pos:pos + n]))
        if isinstance(blocks, ValueError) or len(blocks) != 1:
            sys.exit(f"{path}: byte {pos}: {blocks}")
        pos += n
        db = blocks[0]
        cat = db.get_category()
        records = SPECS[cat].cv_uap.parse(db.get_raw_records())
        if isinstance(records, ValueError):
            sys.exit(f"{path}: CAT{cat:03}: {records}")
        for rec in records:
            items = {name: rule(ns.arg) for name, ns in rec.items_regular.items()}
            out.write(json.dumps({"cat": cat, "items": items}) + "\n")


if __name__ == "__main__":
    main(sys.argv[1])
