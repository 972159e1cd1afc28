"""ANDES 2.0's power flow of the three-winding test network (tests/test_raw_revisions.py), written to
tests/data/andes_three_winding_pflow.csv: the external reference for the importer's star equivalent.

ANDES is GPL and is never imported by the package: this script runs in an environment with the ``validation``
extra (``pip install -e ".[validation]"``, or any Python with andes==2.0.0), on a RAW file written by the
project's own environment:

    python -c "from tests.test_raw_revisions import network_raw as n; open('/tmp/net3w.raw', 'w').write(n(33, True))"
    python tools/andes_three_winding_reference.py /tmp/net3w.raw tests/data/andes_three_winding_pflow.csv
"""

from __future__ import annotations

import csv
import sys

import andes


def main(raw: str, out: str) -> None:
    ss = andes.run(raw, default_config=True, no_output=True, config_option=["PFlow.tol=1e-12", "PFlow.max_iter=50"])
    assert ss.PFlow.converged, "ANDES power flow did not converge"
    rows = [(int(i), float(v), float(a)) for i, v, a in zip(ss.Bus.idx.v, ss.Bus.v.v, ss.Bus.a.v, strict=True)]
    with open(out, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["bus", "v_pu", "a_rad"])
        for i, v, a in rows:
            if i <= 4:  # the file's buses (ANDES numbers its own star point bus)
                w.writerow([i, repr(v), repr(a)])


if __name__ == "__main__":
    main(*sys.argv[1:3])
