"""A scaffold's strut thickness: the one given (``strut_thickness_um``), or the one that gives a
target relative density (``relative_density_target``) on the lattice as built.

The target is met by the chosen ``relative_density_definition``
(:func:`~pcslab.geometry.density.thickness_for_relative_density`; all three are proportional to
``t^2``, so the inverse is closed-form):

* ``periodic`` (the default for a lattice with a period: every generated cell, foams included):
  the infinite lattice's strut volume per period. The same ``t`` for any number of cells, and for
  a foam its own struts' (their lengths vary from foam to foam); a disc is cut from this material.
* ``exact`` (the default for an imported lattice, which has no period): the struts' volume over
  the lattice's own box (node overlap not corrected), so a finite box's surface struts count.
* ``eq13``: the thesis' Eq. 1.3, ``rho = 8.19 (t / Ps)^2``, Harley et al. (2007a)'s relation for
  tetrakaidecahedral (Kelvin) cells; refused for any other cell.

The thickness is resolved where the lattice is built (:func:`pcslab.scaffold.build_lattice`)
and carried in its ``facts`` (``strut_thickness_um``, ``relative_density_target``,
``relative_density_definition``), so that what is cut from the lattice afterwards (a cell study's
largest part, a specimen, a disc) keeps it; summaries report it from there.

``strut_thickness_um`` keeps its default (3.0) in the config when the target is given: a dumped
config reads back the same, and a thickness other than the default beside a target is refused.
"""

from __future__ import annotations

from pcslab.errors import InputError

#: the cells Eq. 1.3 was derived for (Harley et al. 2007a: tetrakaidecahedra)
EQ13_CELLS = ("kelvin",)
#: the keys the lattice's facts carry the resolved thickness in
FACT_KEYS = ("strut_thickness_um", "relative_density_target", "relative_density_definition")


def check_density_keys(cfg, default_thickness_um: float) -> None:
    """Refuse (``ValueError``, one line, the values named) density keys a config cannot use."""
    target, definition = cfg.relative_density_target, cfg.relative_density_definition
    if target is None:
        if definition is not None:
            raise ValueError(
                f"relative_density_definition ({definition!r}) says how relative_density_target is "
                "met; give relative_density_target too, or leave it out"
            )
        return
    if getattr(cfg, "section", "solid") == "pipe":
        raise ValueError(
            f"relative_density_target ({target}) gives the diameter of solid struts; for section 'pipe' give "
            "strut_thickness_um and inner_diameter_um"
        )
    if cfg.strut_thickness_um != default_thickness_um:
        raise ValueError(
            f"give strut_thickness_um ({cfg.strut_thickness_um}) or relative_density_target "
            f"({target}), not both: each sets the strut thickness"
        )
    if definition == "eq13" and cfg.cell not in EQ13_CELLS:
        raise ValueError(
            f"relative_density_definition 'eq13' is the thesis' Eq. 1.3 for Kelvin cells "
            f"(Harley et al. 2007a); it does not apply to cell {cfg.cell!r}: use 'periodic' or 'exact'"
        )
    if definition == "periodic" and cfg.cell == "imported":
        raise ValueError(
            "relative_density_definition 'periodic' needs a lattice with a period; an imported "
            "lattice has none: use 'exact'"
        )


def default_definition(lattice) -> str:
    """``periodic`` for a lattice with a period, else ``exact``."""
    return "periodic" if lattice.periodic else "exact"


def resolve(cfg, lattice):
    """``lattice`` with the strut thickness of ``cfg`` in its facts (``lattice`` itself when the
    config gives the thickness)."""
    from pcslab.geometry.density import thickness_for_relative_density

    target = getattr(cfg, "relative_density_target", None)
    if target is None:
        return lattice
    definition = cfg.relative_density_definition or default_definition(lattice)
    try:
        t = thickness_for_relative_density(lattice, target, definition)
    except InputError as e:
        raise InputError(f"relative_density_target {target} ({definition}): {e}") from None
    facts = {
        "strut_thickness_um": t,
        "relative_density_target": float(target),
        "relative_density_definition": definition,
    }
    return lattice.replace(facts={**lattice.facts, **facts})


def strut_thickness(cfg, lattice=None) -> float:
    """The strut thickness (um) of ``cfg`` on ``lattice``: ``strut_thickness_um``, or the one resolved
    for ``relative_density_target`` when the lattice was built (resolved on ``lattice`` itself if it
    was built otherwise)."""
    target = getattr(cfg, "relative_density_target", None)
    if target is None:
        return float(cfg.strut_thickness_um)
    if lattice is None:
        raise InputError(f"relative_density_target {target} sets the strut thickness on a lattice; none was given")
    facts = lattice.facts
    if facts.get("relative_density_target") == float(target) and "strut_thickness_um" in facts:
        return float(facts["strut_thickness_um"])
    return float(resolve(cfg, lattice).facts["strut_thickness_um"])


def thickness_summary(cfg, lattice=None) -> dict:
    """``strut_thickness_um`` and, where a target set it, the target and its definition."""
    t = strut_thickness(cfg, lattice)
    if getattr(cfg, "relative_density_target", None) is None:
        return {"strut_thickness_um": t}
    resolved = lattice.facts if "relative_density_definition" in lattice.facts else resolve(cfg, lattice).facts
    return {
        "strut_thickness_um": t,
        "relative_density_target": float(cfg.relative_density_target),
        "relative_density_definition": resolved["relative_density_definition"],
    }
