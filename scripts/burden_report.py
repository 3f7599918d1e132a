#!/usr/bin/env python3
"""burden report / burden compare: plots and Markdown from run folders (docs/report.md).

  burden_report.py report RUN... [--out DIR] [--validation JSON] [--validation-md MD]
  burden_report.py compare RUN_A RUN_B [--out DIR]
  burden_report.py gas-study-extract RUN --name SETTING-sSEED --out JSON
  burden_report.py gas-study KEPT [--out DIR]     (scripts/run-gas-study; docs/gas-influence.md)

Exit status: 0 done, 2 bad input (the message names the file)."""
import argparse
import json
import os
import sys

DEBIAN_PYTHON = "/usr/bin/python3"  # Debian's python3-matplotlib lives under this interpreter


def _ensure_matplotlib():
    """Re-runs under Debian's python3 when the python3 on PATH (e.g. a pyenv shim) lacks
    matplotlib/numpy; only Debian's packages are a dependency of burden."""
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError:
        if os.path.realpath(sys.executable) != os.path.realpath(DEBIAN_PYTHON) and \
                os.path.exists(DEBIAN_PYTHON):
            os.execv(DEBIAN_PYTHON, [DEBIAN_PYTHON] + sys.argv)
        sys.stderr.write("burden report: needs matplotlib and numpy "
                         "(apt-get install python3-matplotlib python3-numpy)\n")
        sys.exit(1)


def _parser():
    p = argparse.ArgumentParser(prog="burden", description="Plots and reports of burden runs.")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("report", help="plots and report.md of one or several runs")
    r.add_argument("runs", nargs="+", metavar="RUN", help="run folder (holds summary.json)")
    r.add_argument("--out", help="output folder (default RUN/report for one run, "
                                 "./report for several)")
    r.add_argument("--validation", metavar="JSON",
                   help="also write validation.json (runs matched by case name and tilt)")
    r.add_argument("--validation-md", metavar="MD", help="also write the validation Markdown")
    c = sub.add_parser("compare", help="two runs overlaid, with a table of differences")
    c.add_argument("run_a", metavar="RUN_A")
    c.add_argument("run_b", metavar="RUN_B")
    c.add_argument("--out", help="output folder (default ./compare)")
    e = sub.add_parser("gas-study-extract", help="one run's numbers for the gas study")
    e.add_argument("run", metavar="RUN")
    e.add_argument("--name", required=True, help="SETTING-sSEED, e.g. blower3-s2")
    e.add_argument("--out", required=True, help="the extract to write (JSON)")
    g = sub.add_parser("gas-study", help="the gas study's tables and plot from kept extracts")
    g.add_argument("kept", metavar="KEPT", help="folder of NAME/study.json extracts")
    g.add_argument("--out", default="gas-study", help="output folder (default ./gas-study)")
    return p


def main(argv=None):
    args = _parser().parse_args(argv)
    _ensure_matplotlib()
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from report import documents, validation
    from report.errors import BadInput
    from report.run_data import Run

    try:
        if args.command == "report":
            runs = [Run(folder) for folder in args.runs]
            out = args.out or (os.path.join(runs[0].folder, "report") if len(runs) == 1
                               else "report")
            path, _ = documents.write_report(runs, out)
            print(f"wrote {path}")
            if args.validation or args.validation_md:
                from report import reference
                validation.write(runs, reference.load(), args.validation, args.validation_md,
                                 plot_dir=out)
                print("wrote " + " and ".join(p for p in (args.validation, args.validation_md)
                                              if p))
        elif args.command == "gas-study-extract":
            from report import gas_study
            extract = gas_study.extract(args.run, args.name)
            with open(args.out, "w") as f:
                json.dump(extract, f, indent=1, sort_keys=True)
            print(f"wrote {args.out}")
        elif args.command == "gas-study":
            from report import gas_study
            print(f"wrote {gas_study.write(args.kept, args.out)}")
        else:
            run_a, run_b = Run(args.run_a), Run(args.run_b)
            path, _ = documents.write_compare(run_a, run_b, args.out or "compare")
            print(f"wrote {path}")
    except BadInput as e:
        sys.stderr.write(f"burden {args.command}: error: {e}\n")
        return 2
    except OSError as e:
        sys.stderr.write(f"burden {args.command}: error: {e.filename}: {e.strerror}\n")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
