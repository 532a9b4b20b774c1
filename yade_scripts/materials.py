"""Material files (TOML) -> validated parameters -> YADE materials and contact laws.

The two families share one linear spring-slider (kn, ks, Coulomb mu) and differ only by the
rolling law:
  - no rolling: YADE's FrictMat, ScGeom and Law2_ScGeom_FrictPhys_CundallStrack, no contact
    moment;
  - rolling: CohFrictMat without cohesion, ScGeom6D and Law2_ScGeom6D_CohFrictPhys_CohesionMoment
    with YADE's elastic-plastic rolling spring (Type C of Ai et al. 2011):
    k_r = alphaKr * ks * R1 * R2, |M| <= etaRoll * min(R1, R2) * |Fn|,
    `momentRotationLaw` on every material and `always_use_moment_law` on the law, which
    YADE's defaults leave off (see shared/reference/yade-rolling-resistance.md).
Until bdbb5d7 (2026-12-16) the no-rolling family also ran CohFrictMat with the moment law off.
Both give the same contact stiffnesses and forces to round-off (tests/test_contact_law.py;
measured on a default fill's 9900 contacts: kn, ks and Fn within 6e-16 relative), and the
FrictMat law costs 0.72-0.79 x the time per fill step (benchmarks/contact_law.py;
docs/performance.md, "Contact law").
The bucket and the box walls are "steel": a second material of the same family with the same
stiffness and rolling parameters and the grain-steel friction of 14 deg (reference study),
imposed on grain-steel pairs by a MatchMaker.

Stiffness mapping: YADE sets kn = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2) and ks = poisson * kn for
equal materials, so E = kn_N_m / r_mean makes `kn_N_m` the stiffness between two grains of
mean size (kn scales with the radius) and poisson = ks_kn.
"""
import math
import tomllib
from pathlib import Path

from . import validate as v

SCHEMA = {
    "name": None, "description": None,
    "contact": {"kn_N_m", "ks_kn", "friction", "steel_friction_deg", "damping", "damp_gravity", "restitution",
                "steel_restitution"},
    "rolling": {"enabled", "eta_roll", "alpha_kr"},
    "particles": {"density_kg_m3", "d_mean_m", "d_spread", "distribution"},
    "calibration": None,  # free-form record of targets, achieved values, provenance
    "source_file": None,  # set by load()
}


OPTIONAL = {"distribution", "damp_gravity", "restitution", "steel_restitution"}
"""Keys a material file may leave out: absent, damp_gravity is YADE's default (true) and there is
no contact dashpot, so that a file written before they existed keeps its meaning and its keys."""


def load(path):
    """Return the validated material dict read from a TOML file."""
    path = Path(path)
    if not path.is_file():
        raise v.InputError(f"--material: {str(path)!r} is not a file")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise v.InputError(f"--material: {path.name} is not valid TOML ({err})") from None
    mat = check(data, path.name)
    mat["source_file"] = str(path)
    return mat


def check(data, where="material"):
    """Return `data` with every field checked for type and range (raises InputError)."""
    v.known_keys(where, data, SCHEMA)
    for section in ("contact", "rolling", "particles"):
        if section not in data:
            raise v.InputError(f"{where}: missing table [{section}]")
        v.known_keys(section, data[section], SCHEMA[section])
        missing = sorted(SCHEMA[section] - set(data[section]) - OPTIONAL)
        if missing:
            raise v.InputError(f"{section}.{missing[0]}: missing")
    c, r, p = data["contact"], data["rolling"], data["particles"]
    v.number("contact.kn_N_m", c["kn_N_m"], lo=0, hi=1e9, lo_open=True)  # at 1e9 N/m a 10 mm grain's step is about 5e-7 s, 1/100 of the default's
    v.number("contact.ks_kn", c["ks_kn"], lo=0, hi=1)
    v.number("contact.friction", c["friction"], lo=0, hi=10)
    v.number("contact.steel_friction_deg", c["steel_friction_deg"], lo=0, hi=89)
    v.number("contact.damping", c["damping"], lo=0, hi=0.9)
    if "damp_gravity" in c:
        v.flag("contact.damp_gravity", c["damp_gravity"])
    if "restitution" in c:
        v.number("contact.restitution", c["restitution"], lo=0, hi=1, lo_open=True)
    if "steel_restitution" in c:
        if "restitution" not in c:
            raise v.InputError("contact.steel_restitution: give contact.restitution too")
        # YADE gives a grain-steel pair the mean of the two materials' betan; the steel's must not be negative
        v.number("contact.steel_restitution", c["steel_restitution"], lo=0,
                 hi=steel_restitution_max(c["restitution"]), lo_open=True)
    v.flag("rolling.enabled", r["enabled"])
    v.number("rolling.alpha_kr", r["alpha_kr"], lo=0, hi=100)
    if r["enabled"]:
        # etaRoll = 0 gives no moment and < 0 an uncapped spring in YADE 2023.02a
        v.number("rolling.eta_roll", r["eta_roll"], lo=0, hi=2, lo_open=True)
        v.number("rolling.alpha_kr", r["alpha_kr"], lo=0, hi=100, lo_open=True)
    else:
        v.number("rolling.eta_roll", r["eta_roll"], lo=0, hi=2)
    if r["enabled"] and "restitution" in c:
        raise v.InputError("contact.restitution: the rolling law (CohFrict) has no contact dashpot in YADE "
                           "2023.02a; leave it out for a rolling material")
    v.number("particles.density_kg_m3", p["density_kg_m3"], lo=0, lo_open=True, hi=20000)
    v.number("particles.d_mean_m", p["d_mean_m"], lo=1e-4, hi=0.2)
    v.number("particles.d_spread", p["d_spread"], lo=0, hi=0.5)
    p.setdefault("distribution", "uniform")
    v.choice("particles.distribution", p["distribution"], ("uniform",))
    data.setdefault("name", where)
    return data


def damping_ratio(restitution):
    """Return the normal damping ratio beta = c / (2 sqrt(m* kn)) of a linear spring-dashpot whose
    binary collision has the coefficient of restitution e: beta = -ln e / sqrt(pi^2 + ln^2 e)
    (from e = exp(-pi beta / sqrt(1 - beta^2)); YADE's FrictViscoMat.betan is this beta)."""
    ln_e = math.log(restitution)
    return -ln_e / math.sqrt(math.pi ** 2 + ln_e ** 2)


def steel_restitution_max(restitution):
    """Return the highest grain-steel restitution a grain restitution allows: the one at which the
    steel's betan is 0 (a grain-steel pair takes the mean betan, so its beta is at least half the grains')."""
    b = 0.5 * damping_ratio(restitution)
    return math.exp(-math.pi * b / math.sqrt(1 - b * b))


def betan(mat):
    """Return (grain, steel) betan of a viscous material: the grains' from contact.restitution, the
    steel's such that the mean of the two gives contact.steel_restitution (absent: the grains')."""
    c = mat["contact"]
    grain = damping_ratio(c["restitution"])
    return grain, 2 * damping_ratio(c.get("steel_restitution", c["restitution"])) - grain


def viscous(mat):
    """Return whether the material's contacts carry a normal dashpot (contact.restitution given)."""
    return "restitution" in mat["contact"]


def thickness(mat):
    """Return the out-of-plane thickness t (m) of the 2D layer: the mean particle diameter."""
    return mat["particles"]["d_mean_m"]


LAWS = ("coulomb", "moment")
"""Contact laws: "coulomb" (FrictMat, ScGeom, Cundall-Strack), "moment" (CohFrictMat, ScGeom6D,
CohesionMoment; the rolling family's, and the no-rolling family's until bdbb5d7, 2026-12-16)."""


def law_of(mat, law=None):
    """Return the contact law a scene of `mat` runs: `law` if given, else the family's own."""
    if law is None:
        return "moment" if mat["rolling"]["enabled"] else "coulomb"
    v.choice("law", law, LAWS)
    if mat["rolling"]["enabled"] and law != "moment":
        raise v.InputError("law: a rolling material needs the moment law")
    if viscous(mat) and law != "coulomb":
        raise v.InputError("law: a material with contact.restitution needs the coulomb law (the moment law has no dashpot)")
    return law


def add_to_scene(O, mat, law=None):
    """Append the grain and steel materials to O.materials; return (grain_id, steel_id)."""
    from yade.wrapper import CohFrictMat, FrictMat, FrictViscoMat
    c, r = mat["contact"], mat["rolling"]
    young = c["kn_N_m"] / (0.5 * mat["particles"]["d_mean_m"])
    common = dict(young=young, poisson=c["ks_kn"], density=mat["particles"]["density_kg_m3"])
    if law_of(mat, law) == "moment":
        kind = CohFrictMat
        common.update(isCohesive=False, normalCohesion=0, shearCohesion=0, momentRotationLaw=bool(r["enabled"]),
                      etaRoll=float(r["eta_roll"]) if r["enabled"] else 0.0,
                      alphaKr=float(r["alpha_kr"]) if r["enabled"] else 0.0, alphaKtw=0.0, etaTwist=0.0)
    elif viscous(mat):
        kind = FrictViscoMat
    else:
        kind = FrictMat
    grain_only, steel_only = {}, {}
    if kind is FrictViscoMat:
        grain_only["betan"], steel_only["betan"] = betan(mat)
    grain = O.materials.append(kind(frictionAngle=math.atan(c["friction"]), label="grain", **common, **grain_only))
    steel = O.materials.append(kind(frictionAngle=math.radians(c["steel_friction_deg"]), label="steel", **common,
                                    **steel_only))
    return grain, steel


def kn_scaled(mat, factor):
    """Return a copy of material `mat` with its contact stiffness kn times `factor`, named
    <name>-kn-factor-<factor>: a softer contact is a numerical choice (a shorter run), not the
    corn's modulus (benchmarks/speed_accuracy.toml; Lommen, Schott & Lodewijks 2014)."""
    v.number("kn_factor", factor, lo=1e-4, hi=4.0)
    scaled = {k: dict(val) if isinstance(val, dict) else val for k, val in mat.items()}
    scaled["contact"]["kn_N_m"] = mat["contact"]["kn_N_m"] * factor
    scaled["name"] = f"{mat['name']}-kn-factor-{factor:g}"
    return scaled


def scale_stiffness(O, factor, mass_factor=1.0):
    """Multiply every material's young and every existing contact's kn, ks (and kr) by `factor`,
    and a dashpot's cn by sqrt(factor * mass_factor), the change of sqrt(m* kn) when the grains'
    masses change by mass_factor too, so that its damping ratio stays (pitfall 5: contact physics
    is fixed when a contact forms, so materials and contacts must both change)."""
    for m in O.materials:
        m.young *= factor
    for i in O.interactions:
        if i.isReal:
            i.phys.kn *= factor
            i.phys.ks *= factor
            if hasattr(i.phys, "kr"):
                i.phys.kr *= factor
            if hasattr(i.phys, "cn"):
                i.phys.cn *= math.sqrt(factor * mass_factor)
                i.phys.cn_crit *= math.sqrt(factor * mass_factor)


def interaction_loop(mat, grain_id, steel_id, law=None):
    """Return the InteractionLoop of the contact law (default the family's, see law_of)."""
    from yade import wrapper as w
    steel_angle = math.radians(mat["contact"]["steel_friction_deg"])
    friction = w.MatchMaker(matches=((grain_id, steel_id, steel_angle), (steel_id, steel_id, steel_angle)), algo="min")
    if law_of(mat, law) == "coulomb" and viscous(mat):
        return w.InteractionLoop([w.Ig2_Sphere_Sphere_ScGeom(), w.Ig2_Box_Sphere_ScGeom(), w.Ig2_Facet_Sphere_ScGeom()],
                                 [w.Ip2_FrictViscoMat_FrictViscoMat_FrictViscoPhys(frictAngle=friction)],
                                 [w.Law2_ScGeom_FrictViscoPhys_CundallStrackVisco()])
    if law_of(mat, law) == "coulomb":
        return w.InteractionLoop([w.Ig2_Sphere_Sphere_ScGeom(), w.Ig2_Box_Sphere_ScGeom(), w.Ig2_Facet_Sphere_ScGeom()],
                                 [w.Ip2_FrictMat_FrictMat_FrictPhys(frictAngle=friction)],
                                 [w.Law2_ScGeom_FrictPhys_CundallStrack()])
    return w.InteractionLoop([w.Ig2_Sphere_Sphere_ScGeom6D(), w.Ig2_Box_Sphere_ScGeom6D(), w.Ig2_Facet_Sphere_ScGeom6D()],
                             [w.Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(frictAngle=friction)],
                             [w.Law2_ScGeom6D_CohFrictPhys_CohesionMoment(
                                 useIncrementalForm=True, always_use_moment_law=bool(mat["rolling"]["enabled"]))])


def dumps(mat, header=""):
    """Return the material as TOML text (the inverse of load for the keys in SCHEMA)."""
    lines = [f"# {h}" if h else "#" for h in header.splitlines()] if header else []
    top = {k: val for k, val in mat.items() if not isinstance(val, dict) and k != "source_file"}
    lines += [f"{k} = {_toml_value(val)}" for k, val in top.items()]
    _toml_tables(lines, [], {k: val for k, val in mat.items() if isinstance(val, dict)})
    return "\n".join(lines) + "\n"


def _toml_tables(lines, prefix, tables):
    for name, table in tables.items():
        lines += ["", f"[{'.'.join(prefix + [name])}]"]
        lines += [f"{k} = {_toml_value(val)}" for k, val in table.items() if not isinstance(val, dict)]
        _toml_tables(lines, prefix + [name], {k: val for k, val in table.items() if isinstance(val, dict)})


def _toml_value(val):
    if isinstance(val, bool):
        return "true" if val else "false"
    if isinstance(val, (int, float)):
        return repr(val)
    if isinstance(val, str):
        return '"' + val.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(val, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in val) + "]"
    raise TypeError(f"cannot write {type(val).__name__} to TOML")
