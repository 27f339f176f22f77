"""What every benchmark script shares: its command line and where the report goes."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence


def script_main(doc: str, run: Callable[..., str], options: Sequence[tuple] = (),
                argv: Sequence[str] | None = None) -> int:
    """Parse ``--out`` and the script's ``options`` ((flag, argparse kwargs) pairs),
    call ``run`` with the parsed options as keywords, print the report and write it to
    ``--out`` when given."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    for flag, kw in options:
        ap.add_argument(flag, **kw)
    ap.add_argument("--out", default=None, help="also write the report to this file")
    args = vars(ap.parse_args(argv))
    out = args.pop("out")
    report = run(**args)
    print(report)
    if out:
        with open(out, "w") as f:
            f.write(report + "\n")
    return 0
