"""Material files that differ from a base material in named fields, kept where a study keeps its
results, so that each fill's material is a file its record names."""
import copy
from pathlib import Path

from yade_scripts import materials, records, validate


def variant_name(mat, setting, x):
    """Return the name of material `mat`'s variant at value x of a setting (e.g. "kn-factor"): the
    benchmarks name their variants so, so that the fill store keeps one fill of each."""
    return f"{mat['name']}-{setting}-{x:g}"


def material_variant(base, name, note, out, remove=(), **sections):
    """Write the material file `base` with the [contact] keys `remove` taken out and then the keys
    of each section {key: value} set (e.g. contact={"kn_N_m": 2e4}) as <out>/materials/<name>.toml,
    headed by `note`, unless that file already holds the same text; return its path. The variant
    passes the materials' checks first, so nothing is written for a value out of range."""
    mat = copy.deepcopy(materials.load(base))
    for k in remove:
        mat["contact"].pop(k, None)
    for section, values in sections.items():
        if section not in mat:
            raise validate.InputError(f"{name}: a material has no section {section!r} (sections: "
                                      f"{', '.join(k for k, val in mat.items() if isinstance(val, dict))})")
        mat[section].update(values)
    mat["name"] = name
    materials.check(mat, name)
    mat.pop("source_file")
    path = Path(out) / "materials" / f"{name}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = materials.dumps(mat, note)
    if not path.exists() or path.read_text() != text:
        records.atomic_write_text(path, text)
    return path


def kn_variant(base, factor, out, note):
    """Return the file of material `base` with kn times `factor` (the variant named "kn-factor"),
    headed by `note`: a softer contact is a numerical choice, not the corn's modulus."""
    mat = materials.kn_scaled(materials.load(base), factor)
    return material_variant(base, mat["name"], note, out, contact={"kn_N_m": mat["contact"]["kn_N_m"]})
