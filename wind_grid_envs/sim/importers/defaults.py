"""Default machine dynamics for imported generators that come without dynamic data (every MATPOWER generator; a
PSS/E generator without a DYR machine record).

``gencls`` (the default): the classical model, H = 5 s on the machine base (a typical large thermal unit, 2-9 s
in Kundur 1994, Table 3.2), x'd = 0.3 pu machine base (Kundur's typical transient reactance, Table 4.2:
0.15-0.4 pu), D = 0 and ra = 0: no damping beyond the network's, so the swings show the network itself.
Constant mechanical power and constant field voltage (no governor, no exciter).

``genrou``: a round-rotor machine with the typical data of Kundur (1994) Example 12.6 (the two-area system's
units, also its Table 4.2 ranges): xd 1.8, xq 1.7, x'd 0.3, x'q 0.55, x''d = x''q 0.25, xl 0.2, ra 0.0025 pu
machine base; T'd0 8, T''d0 0.03, T'q0 0.4, T''q0 0.05 s; H 6.5 s; D 0; no saturation; no exciter or governor.
"""

from __future__ import annotations

from .common import TableBuilder

H_S = 5.0
XD1_PU = 0.3

GENROU_TYPICAL = {
    "M": 13.0,
    "D": 0.0,
    "ra": 0.0025,
    "xl": 0.2,
    "xd": 1.8,
    "xq": 1.7,
    "xd1": 0.3,
    "xq1": 0.55,
    "xd2": 0.25,
    "xq2": 0.25,
    "Td10": 8.0,
    "Td20": 0.03,
    "Tq10": 0.4,
    "Tq20": 0.05,
    "S10": 0.0,
    "S12": 0.0,
}
DYNAMICS = ("gencls", "genrou")
GENCLS_TEXT = f"GENCLS with H = {H_S} s (M = 2H), x'd = {XD1_PU} pu, D = 0, ra = 0 (machine base)"
GENROU_TEXT = (
    "GENROU with the typical data of Kundur (1994) Example 12.6 (H = 6.5 s, x'd 0.3, x''d 0.25 pu), no controls"
)

MACHINE_UNITS = {
    "sn_mva": "MVA",
    "vn_kv": "kV",
    "M": "s (M = 2H, machine base)",
    "D": "pu (machine base)",
    "ra": "pu (machine base)",
    "xd1": "pu (machine base)",
}
GENROU_UNITS = (
    MACHINE_UNITS
    | {c: "pu (machine base)" for c in ("xl", "xd", "xq", "xq1", "xd2", "xq2")}
    | {
        "Td10": "s",
        "Td20": "s",
        "Tq10": "s",
        "Tq20": "s",
        "S10": "pu (saturation at 1.0 pu flux)",
        "S12": "pu (saturation at 1.2 pu flux)",
    }
)
GENCLS_COLUMNS = ["id", "gen", "sn_mva", "vn_kv", "M", "D", "ra", "xd1"]
GENROU_COLUMNS = [
    "id",
    "gen",
    "sn_mva",
    "vn_kv",
    "M",
    "D",
    "ra",
    "xl",
    "xd",
    "xq",
    "xd1",
    "xq1",
    "xd2",
    "xq2",
    "Td10",
    "Td20",
    "Tq10",
    "Tq20",
    "S10",
    "S12",
]


def machine_tables(source: str) -> tuple[TableBuilder, TableBuilder]:
    """Empty ``genrou`` and ``gencls`` tables."""
    return (
        TableBuilder("genrou", GENROU_COLUMNS, GENROU_UNITS, source),
        TableBuilder("gencls", GENCLS_COLUMNS, MACHINE_UNITS, source),
    )


def add_default_machine(
    kind: str,
    genrou: TableBuilder,
    gencls: TableBuilder,
    origin: str,
    mid: int,
    gen: int,
    sn: float,
    vn: float,
    xd1: float | None = None,
    ra: float | None = None,
) -> None:
    """One default machine (module docstring); ``xd1``/``ra`` override GENCLS's x'd and ra (PSS/E ZSORCE)."""
    if kind == "genrou":
        genrou.add(origin, id=mid, gen=gen, sn_mva=sn, vn_kv=vn, **GENROU_TYPICAL)
    else:
        gencls.add(
            origin,
            id=mid,
            gen=gen,
            sn_mva=sn,
            vn_kv=vn,
            M=2.0 * H_S,
            D=0.0,
            ra=0.0 if ra is None else ra,
            xd1=XD1_PU if xd1 is None else xd1,
        )
