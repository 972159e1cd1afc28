"""PSS/E dynamics data files (``.dyr``) for the machines of a RAW file (:mod:`.psse`).

Format: PSS/E Program Operation Manual, "Dynamics Data File Contents", and the PSS/E Model Library for each
model's parameters (CONs and ICONs, in this order). A record is ``IBUS 'MODEL' ID p1 p2 ... /``; it may span
lines and ends with ``/`` (the rest of that line is a comment). Models read, on the machine's own base
(MBASE of its RAW generator record, BASKV of its bus), into the engine's tables:

=======  ============================================================================  ===========
model    parameters (PSS/E order)                                                      table
=======  ============================================================================  ===========
GENROU   T'do T''do T'qo T''qo H D Xd Xq X'd X'q X''d Xl S(1.0) S(1.2)                  genrou
GENCLS   H D                                                                           gencls
IEEEX1   TR KA TA TB TC VRMAX VRMIN KE TE KF TF1 Switch E1 SE(E1) E2 SE(E2)            ieeex1
EXDC2    TR KA TA TB TC VRMAX VRMIN KE TE KF TF1 Switch E1 SE(E1) E2 SE(E2)            exdc2
SEXS     TA/TB TB K TE EMIN EMAX                                                       sexs
ESDC2A   TR KA TA TB TC VRMAX VRMIN KE TE KF TF1 Switch E1 SE(E1) E2 SE(E2)            esdc2a
ESST3A   TR VIMAX VIMIN KM TC TB KA TA VRMAX VRMIN KG KP KI VBMAX KC XL VGMAX THETAP    esst3a
         TM VMMAX VMMIN (KI, XL times SBASE / MBASE: the engine applies them to the system-base current)
EXST1    TR VIMAX VIMIN TC TB KA TA VRMAX VRMIN KC KF TF                               exst1
TGOV1    R T1 VMAX VMIN T2 T3 Dt                                                       tgov1
IEEEG1   JBUS M (ICONs) K T1 T2 T3 UO UC PMAX PMIN T4 K1 K2 T5 K3 K4 T6 K5 K6 T7 K7    ieeeg1
         K8 (on MBASE: Tn = MBASE; a cross-compound unit, JBUS != 0, is reported and skipped)
IEEEST   ICS IB (ICONs) A1 A2 A3 A4 A5 A6 T1 T2 T3 T4 T5 T6 KS LSMAX LSMIN VCU VCL     ieeest
=======  ============================================================================  ===========

M = 2H; GENROU has x''q = x''d and takes ra = ZR from the generator's ZSORCE (PSS/E's armature resistance),
GENCLS takes x'd = ZX and ra = ZR. IEEEST ICS is the engine's MODE (1 speed, 2 bus frequency, measured by a
BusFreq the case gets on the sensed bus with its default filters, 3 electrical power, 4 accelerating power, 5 bus
voltage; 6, dV/dt, is not implemented and skipped with a report) and IB its remote bus (0: its own). Any other
model is skipped and reported with its bus and line, as is a control whose machine has no machine model.
A RAW machine without a DYR machine model gets the default dynamics (:mod:`.defaults`).
A record without its ``/``, with a wrong number of parameters or a non-number is a CaseError naming the line.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from ..case import SCHEMA
from ..models import ieeest as ieeest_family
from .common import ImportReport, TableBuilder, file_error
from .psse import Tok, split_fields

#: the DC exciters' CONs (IEEEX1 and EXDC2 share them; SWITCH is read and not used)
_DC_EXCITER = ("TR", "KA", "TA", "TB", "TC", "VRMAX", "VRMIN", "KE", "TE", "KF1", "TF1", "SWITCH", "E1", "SE1", "E2",
               "SE2")  # fmt: skip
_DC_UNITS = {c: "s" for c in ("TR", "TA", "TC", "TB", "TE", "TF1")} | {
    c: "pu" for c in ("KF1", "KA", "KE", "VRMAX", "VRMIN", "E1", "SE1", "E2", "SE2")
}
_TGOV_UNITS = {
    "R": "pu (machine base)",
    "VMAX": "pu (machine base)",
    "VMIN": "pu (machine base)",
    "T1": "s",
    "T2": "s",
    "T3": "s",
    "Dt": "pu (machine base)",
}


_ESDC2A = ("TR", "KA", "TA", "TB", "TC", "VRMAX", "VRMIN", "KE", "TE", "KF", "TF1", "SWITCH", "E1", "SE1", "E2", "SE2")
_ESDC2A_UNITS = {c: "s" for c in ("TR", "TA", "TB", "TC", "TE", "TF1")} | {
    c: "pu" for c in ("KA", "VRMAX", "VRMIN", "KE", "KF", "E1", "SE1", "E2", "SE2")
}


_ESST3A = ("TR", "VIMAX", "VIMIN", "KM", "TC", "TB", "KA", "TA", "VRMAX", "VRMIN", "KG", "KP", "KI", "VBMAX", "KC",
           "XL", "VGMAX", "THETAP", "TM", "VMMAX", "VMMIN")  # fmt: skip
_ESST3A_UNITS = (
    {c: "s" for c in ("TR", "TC", "TB", "TA", "TM")}
    | {"THETAP": "deg"}
    | {c: "pu" for c in _ESST3A if c not in ("TR", "TC", "TB", "TA", "TM", "THETAP")}
)


_IEEEG1 = ("JBUS", "M", "K", "T1", "T2", "T3", "UO", "UC", "PMAX", "PMIN", "T4", "K1", "K2", "T5", "K3", "K4", "T6",
           "K5", "K6", "T7", "K7", "K8")  # fmt: skip
_IEEEG1_UNITS = {c: "s" for c in ("T1", "T2", "T3", "T4", "T5", "T6", "T7")} | {
    "K": "pu (MBASE)", "UO": "pu/s (system base)", "UC": "pu/s (system base)", "PMAX": "pu (MBASE)",
    "PMIN": "pu (MBASE)", "Tn": "MVA", "wref0": "pu"} | {f"K{i}": "pu" for i in range(1, 9)}  # fmt: skip


@dataclass(frozen=True)
class ControlModel:
    """A machine control a DYR record may hold: its engine table, its kind (a machine has one of each kind), its
    CONs in the PSS/E Model Library's order, named as the table's columns (a name the table lacks is read and
    dropped), and the units of its table's float columns."""

    table: str
    kind: str
    params: tuple[str, ...]
    units: dict[str, str]
    note: str = ""
    #: columns PSS/E applies to the machine-base current that the engine applies to the system-base one, as ANDES
    #: does: multiplied by SBASE / MBASE on import (a current on MBASE is I_sys SBASE / MBASE)
    per_system_current: tuple[str, ...] = ()
    #: ``unread(p)``: why a record with parameters ``p`` is skipped (reported), or None to read it
    unread: Callable | None = None
    #: ``extra(p, machine)``: the values of the table columns ``implied`` by the record, not among its CONs
    extra: Callable | None = None
    implied: tuple[str, ...] = ()


#: the machine controls the importer reads, by PSS/E model name (IEEEST, with its ICONs, is read on its own)
CONTROL_MODELS = {
    "IEEEX1": ControlModel("ieeex1", "exciter", _DC_EXCITER, _DC_UNITS, "KF -> KF1"),
    "EXDC2": ControlModel("exdc2", "exciter", _DC_EXCITER, _DC_UNITS, "KF -> KF1"),
    "SEXS": ControlModel(
        "sexs",
        "exciter",
        ("TATB", "TB", "K", "TE", "EMIN", "EMAX"),
        {"TATB": "pu", "TB": "s", "K": "pu", "TE": "s", "EMIN": "pu", "EMAX": "pu"},
        "TA/TB -> TATB",
    ),
    "ESDC2A": ControlModel("esdc2a", "exciter", _ESDC2A, _ESDC2A_UNITS),
    "EXST1": ControlModel(
        "exst1",
        "exciter",
        ("TR", "VIMAX", "VIMIN", "TC", "TB", "KA", "TA", "VRMAX", "VRMIN", "KC", "KF", "TF"),
        {c: "s" for c in ("TR", "TC", "TB", "TA", "TF")}
        | {c: "pu" for c in ("VIMAX", "VIMIN", "KA", "VRMAX", "VRMIN", "KC", "KF")},
        "its output limits VRMAX, VRMIN, KC kept, not applied",
    ),
    "ESST3A": ControlModel("esst3a", "exciter", _ESST3A, _ESST3A_UNITS, "KI, XL times SBASE / MBASE", ("KI", "XL")),
    "IEEEG1": ControlModel(
        "ieeeg1",
        "governor",
        _IEEEG1,
        _IEEEG1_UNITS,
        "on MBASE: Tn = MBASE",
        unread=lambda p: "a cross-compound IEEEG1 (JBUS != 0) is not read" if p["JBUS"] != 0 else None,
        extra=lambda p, m: {"syn2": 0, "Tn": m.mbase, "wref0": 1.0},
        implied=("syn2", "Tn", "wref0"),
    ),
    "TGOV1": ControlModel("tgov1", "governor", ("R", "T1", "VMAX", "VMIN", "T2", "T3", "Dt"), _TGOV_UNITS),
}
#: each model's parameters in its PSS/E order (ICONs first for IEEEST)
PARAMS = {
    "GENROU": ("Td10", "Td20", "Tq10", "Tq20", "H", "D", "xd", "xq", "xd1", "xq1", "xd2", "xl", "S10", "S12"),
    "GENCLS": ("H", "D"),
    **{name: m.params for name, m in CONTROL_MODELS.items()},
    "IEEEST": ("ICS", "IB", *ieeest_family.PSSE_PARAMS),
}
MACHINE_MODELS = ("GENROU", "GENCLS")
PSS_COLUMNS = [c for c in ieeest_family.TABLE_SCHEMA if c != "busf"]  # ICS 2 reads the BusFreq on its bus
PSS_UNITS = {c: "s" for c in PSS_COLUMNS[4:16]} | {
    "KS": "pu",
    "LSMAX": "pu",
    "LSMIN": "pu",
    "VCU": "pu (0: off)",
    "VCL": "pu (0: off)",
    "MODE": "PSS/E ICS: 1 speed, 2 bus frequency, 3 electrical power (machine base), 4 accelerating power, 5 bus "
    "voltage",
}


def _columns(model: ControlModel) -> list[str]:
    """The columns of a control's table that its record fills (the schema's order, after id and machine)."""
    return [c for c in SCHEMA[model.table] if c not in ("id", "machine") and (c in model.params or c in model.implied)]


def records(path: Path, text: str) -> list[tuple[int, list[Tok]]]:
    """``(first line, fields)`` of every ``/``-terminated record."""
    out, cur, start = [], [], 0
    for n, line in enumerate(text.splitlines(), start=1):
        toks, ended = split_fields(line, path, n)
        toks = [t for t in toks if t is not None]
        if toks and not cur:
            start = n
        cur += toks
        if ended:
            if cur:
                out.append((start, cur))
            cur = []
    if cur:
        model = cur[1] if len(cur) > 1 else "?"
        raise file_error(path, start, f"the record {str(model)!r} starting here is not terminated with '/'")
    return out


def _num(path, line, model, name, tok) -> float:
    try:
        if tok.quoted or "_" in str(tok):  # Python's float() reads 4_50.0 as 450.0; PSS/E does not
            raise ValueError
        return float(tok)
    except ValueError:
        raise file_error(
            path,
            line,
            f"{model} record: parameter {name} must be a number, got {str(tok)!r} (is a "
            "'/' missing at the end of this record?)",
        ) from None


def read_dyr(
    path: Path, machines: dict, genrou: TableBuilder, gencls: TableBuilder, rep: ImportReport, sbase: float = 100.0
) -> list[TableBuilder]:
    """Fill the machine tables from the DYR ``path`` for the RAW ``machines`` ({(bus, id): Machine}); return the
    control tables (one per :data:`CONTROL_MODELS` entry, then ieeest)."""
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise file_error(path, None, f"cannot be read: {exc}") from exc
    fname = path.name
    src = f"imported from {fname}"
    tabs = {
        name: TableBuilder(m.table, ["id", "machine", *_columns(m)], m.units,
                           f"{src} ({name}{'; ' + m.note if m.note else ''})")
        for name, m in CONTROL_MODELS.items()
    }  # fmt: skip
    tabs["IEEEST"] = TableBuilder("ieeest", PSS_COLUMNS, PSS_UNITS, f"{src} (IEEEST; ICS -> MODE, IB -> bus)")
    genrou.source = gencls.source = f"{src} (machine base: MBASE and ZSORCE of the RAW generator; M = 2H)"
    parsed = []
    for line, toks in records(path, text):
        try:
            bus = int(toks[0]) if not toks[0].quoted else None
        except ValueError:
            bus = None
        if bus is None:  # not a PSS/E dynamic record: ANDES's own lines (Toggle, Fault, Alter, ...) are of this kind
            what = " ".join(str(t) for t in toks[:3])
            rep.skip(
                fname, line, f"record {what!r}", "not a PSS/E dynamic record (it does not start with a bus number)"
            )
            continue
        model = str(toks[1]).strip().upper() if len(toks) > 1 else ""
        if model not in PARAMS:
            rep.skip(fname, line, f"model {model or '?'} at bus {bus}", "model not supported by the engine")
            continue
        if len(toks) < 3:
            raise file_error(path, line, f"{model} record at bus {bus}: no machine ID")
        mid = str(toks[2]).strip()
        names = PARAMS[model]
        vals = toks[3:]
        if len(vals) != len(names):
            hint = ""
            if any(t.quoted for t in vals):
                hint = " (a '/' is missing at the end of this record: the next record is read into it)"
            raise file_error(
                path,
                line,
                f"{model} record at bus {bus} machine '{mid}': {len(vals)} parameters, "
                f"PSS/E {model} has {len(names)} ({' '.join(names)}){hint}",
            )
        p = {nm: _num(path, line, model, nm, t) for nm, t in zip(names, vals, strict=True)}
        parsed.append((line, bus, model, mid, p))

    have: dict[int, int] = {}  # machine id -> line of its machine model
    seen: dict[tuple[str, int], int] = {}
    for line, bus, model, mid, p in sorted(parsed, key=lambda r: r[2] not in MACHINE_MODELS):
        m = machines.get((bus, mid))
        what = f"{model} at bus {bus} machine '{mid}'"
        if m is None:
            rep.skip(fname, line, what, "no generator in service with this bus and ID in the RAW file")
            continue
        origin = f"{fname} line {line}"
        if model in MACHINE_MODELS:
            if m.mid in have:
                raise file_error(path, line, f"{what}: a second machine model (the first is at line {have[m.mid]})")
            have[m.mid] = line
            common = {
                "id": m.mid,
                "gen": m.gen,
                "sn_mva": m.mbase,
                "vn_kv": m.vn,
                "M": 2.0 * p["H"],
                "D": p["D"],
                "ra": m.zr,
            }
            if model == "GENCLS":
                if not m.zx > 0:
                    raise file_error(
                        path,
                        line,
                        f"{what}: GENCLS takes x'd = ZX of its generator (RAW line {m.line}), which is {m.zx}",
                    )
                gencls.add(origin, **common, xd1=m.zx)
            else:
                genrou.add(origin, **common, **{k: p[k] for k in PARAMS["GENROU"] if k not in ("H", "D")}, xq2=p["xd2"])
                if abs(m.zx - p["xd2"]) > 1e-12:
                    rep.assume(
                        f"GENROU x''d is used for the machine; the generator's ZSORCE ZX differs: {what} "
                        f"(x''d {p['xd2']}, ZX {m.zx})"
                    )
            continue
        if m.mid not in have:
            rep.skip(fname, line, what, "its machine has no GENROU/GENCLS record in the DYR file")
            continue
        kind = CONTROL_MODELS[model].kind if model in CONTROL_MODELS else "PSS"
        if (kind, m.mid) in seen:
            raise file_error(
                path, line, f"{what}: a second {kind} for this machine (the first is at line {seen[(kind, m.mid)]})"
            )
        seen[(kind, m.mid)] = line
        if "SWITCH" in p:
            if p["SWITCH"] != 0:
                rep.assume(f"{model} Switch is not used (the engine's exciter has no alternative input): {what}")
            if p["KE"] == 0:
                rep.assume(f"{model} KE = 0 is kept as 0 (PSS/E would set KE so that VR starts at zero): {what}")
        if model in CONTROL_MODELS:
            cm = CONTROL_MODELS[model]
            why = cm.unread(p) if cm.unread else None
            if why:
                rep.skip(fname, line, what, why)
                del seen[(kind, m.mid)]  # (a stabiliser of this machine then has no exciter)
                continue
            more = cm.extra(p, m) if cm.extra else {}
            vals = {c: more[c] if c in more else p[c] * (sbase / m.mbase if c in cm.per_system_current else 1.0)
                    for c in _columns(cm)}  # fmt: skip
            tabs[model].add(origin, id=m.mid, machine=m.mid, **vals)
        else:
            ics, ib = p["ICS"], p["IB"]
            if ics not in (1.0, 2.0, 3.0, 4.0, 5.0):
                rep.skip(fname, line, what, f"IEEEST ICS {ics:g} (6: dV/dt input) is not implemented")
                continue
            if ics == 2.0:
                rep.assume(f"IEEEST ICS 2 reads a BusFreq on its bus with Tf = 0.02 s, Tw = 0.1 s (ANDES's): {what}")
            tabs[model].add(
                origin, id=m.mid, machine=m.mid, MODE=int(ics), bus=abs(int(ib)), **{c: p[c] for c in PSS_COLUMNS[4:]}
            )
    _drop_stabilisers_without_exciter(tabs["IEEEST"], seen, fname, rep)
    return list(tabs.values())


def _drop_stabilisers_without_exciter(pss: TableBuilder, seen: dict, fname: str, rep: ImportReport) -> None:
    """A stabiliser acts through its machine's exciter: one whose machine has no exciter read (none in the file,
    or one skipped) would drive nothing, so it is reported and skipped. ``seen``: (kind, machine id) -> line."""
    keep = [i for i, row in enumerate(pss.rows) if ("exciter", row[1]) in seen]
    for i in sorted(set(range(len(pss.rows))) - set(keep)):
        mid = pss.rows[i][1]
        line = int(pss.origins[i].rsplit(" ", 1)[1])
        rep.skip(fname, line, f"IEEEST of machine {mid}", "its machine has no exciter read (its output would drive "
                                                               "nothing)")  # fmt: skip
    pss.rows = [pss.rows[i] for i in keep]
    pss.origins = [pss.origins[i] for i in keep]
