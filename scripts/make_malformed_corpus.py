#!/usr/bin/env python3
"""Writes tests/data/malformed/<kind>/: malformed variants of valid inputs
(the tiny experiment, a small scene, a short LVM log, a catman CSV log), one file per failure
mode the program must refuse cleanly. The regression test replays every file
in these folders (and every crash scripts/fuzz finds is added beside them).
    scripts/make_malformed_corpus.py
"""
import os
import pathlib

root = pathlib.Path(__file__).resolve().parent.parent
data = root / "tests" / "data"
out = data / "malformed"

experiment = (data / "experiments" / "tiny.yaml").read_text()
lvm = (data / "lvm" / "short.lvm").read_text()
csv = ('"Time";"wall gauge 1";"wall gauge 2";"Comment"\n"s";"kg";"kg";""\n'
       "0,0000;0,0012;-0,0003;tare\n0,0005;0,0011;-0,0001;\n0,0010;0,0013;0,0002;\n0,0015;0,0010;0,0000;\n")
scene = """materials:
  glass: {E: 1.0e10, nu: 0.2, rho: 2500}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.9}
simulation:
  duration: 0.001
  timestep: 5.0e-7
walls:
  - {name: base, type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: glass}
particles:
  - {position: [0, 0, 0.003], velocity: [0, 0, -0.1], radius: 0.002, material: glass}
"""


def variants(text, kind):
    lines = text.splitlines(keepends=True)
    v = {
        "empty": "",
        "only_whitespace": "   \n\t\n",
        "truncated_half": text[: len(text) // 2],
        "truncated_one_line": "".join(lines[:1]),
        "binary_junk": bytes(range(256)).decode("latin-1") * 4,
        "nul_bytes": text.replace("\n", "\0\n", 3),
        "utf16": text.encode("utf-16").decode("latin-1"),
        "crlf": text.replace("\n", "\r\n"),
        "very_long_line": "x" * 200000 + "\n" + text,
    }
    if kind in ("experiment", "scene"):
        v.update({
            "yaml_syntax": text.replace("\nmaterials:", "\nmaterials: [", 1) if kind == "scene" else text.replace("\ntube:", "\ntube: [", 1),
            "tabs_for_indent": text.replace("  ", "\t"),
            "nan_number": text.replace("0.2", ".nan", 1) if "0.2" in text else text + "x: .nan\n",
            "inf_number": text.replace("2500", ".inf", 1),
            "huge_number": text.replace("2500", "1e308000", 1),
            "negative_density": text.replace("2500", "-2500", 1),
            "text_for_number": text.replace("2500", "heavy", 1),
            "unit_suffix": text.replace("2500", "2500 kg/m^3", 1),
            "sequence_for_map": "- " + text.replace("\n", "\n  "),
            "scalar_document": "42\n",
            "duplicate_key": text + lines[0] if lines else text,
            "deep_nesting": "a: " + "[" * 5000 + "]" * 5000 + "\n",
            "anchor_bomb": "a: &a [x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a]\n"
                           "c: &c [*b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c, *c]\n"
                           "e: [*d, *d, *d, *d, *d, *d, *d, *d]\n",
        })
    if kind == "experiment":
        v.update({
            "unknown_key": text.replace("protocol:", "protocol:\n  stpes: 3", 1),
            "steps_zero": text + "\n" if "steps:" not in text else text.replace("steps:", "steps: 0 #", 1),
            "steps_huge": text.replace("steps:", "steps: 1000000000 #", 1),
            "timestep_above_bound": text + "numerics: {timestep: 1.0}\n",
            "negative_flux": text.replace("flux:", "flux: -1 #", 1),
        })
    if kind == "scene":
        v.update({
            "particle_without_radius": text.replace("radius: 0.002, ", ""),
            "unknown_material": text.replace("material: glass}\n", "material: steel}\n", 1),
            "zero_radius": text.replace("radius: 0.002", "radius: 0"),
            "vector_too_short": text.replace("[0, 0, 0.003]", "[0, 0]"),
        })
    if kind == "lvm":
        v.update({
            "no_header_end": text.replace("***End_of_Header***", "", 2),
            "missing_file_header": text[text.index("***End_of_Header***") + 20:],
            "wrong_separator": text.replace("\t", ";"),
            "non_numeric_cell": text.replace("0,914018", "zero", 1),
            "nan_cell": text.replace("0,914018", "NaN", 1),
            "huge_number": text.replace("0,914018", "1E+999999", 1),
            "channels_huge": text.replace("Channels\t2", "Channels\t2000000000", 1),
            "channels_negative": text.replace("Channels\t2", "Channels\t-3", 1),
            "samples_text": text.replace("Samples\t10\t10", "Samples\tmany\tmany", 1),
            "ragged_rows": text + "\t1,0\t2,0\t3,0\t4,0\t5,0\n\t1,0\n",
            "header_only": text[: text.rindex("***End_of_Header***") + 20],
            "decimal_point_mismatch": text.replace("0,", "0.", 5),
        })
    if kind == "csv":
        v.update({
            "missing_units_row": "".join(lines[:1]),
            "too_few_columns": '"Time";"Comment"\n"s";""\n0,0;x\n',
            "wrong_separator": text.replace(";", ","),
            "non_numeric_cell": text.replace("0,0011", "abc", 1),
            "huge_number": text.replace("0,0011", "1E+999999", 1),
            "ragged_rows": text + "0,0020;1,0\n",
            "time_not_increasing": text.replace("0,0005;", "0,0000;", 1),
        })
    return v


for kind, base in (("experiment", experiment), ("scene", scene), ("lvm", lvm), ("csv", csv)):
    d = out / kind
    d.mkdir(parents=True, exist_ok=True)
    for name, body in variants(base, kind).items():
        ext = {"lvm": ".lvm", "csv": ".csv"}.get(kind, ".yaml")
        (d / (name + ext)).write_bytes(body.encode("latin-1", errors="replace"))
    ext = {"lvm": ".lvm", "csv": ".csv"}.get(kind, ".yaml")
    os.makedirs(d / ("a_directory" + ext), exist_ok=True)
    keep = d / ("a_directory" + ext) / ".keep"
    keep.write_text("a file that is a directory: the folder must be refused, not read\n")
print("wrote", out)
