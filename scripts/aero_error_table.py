"""Print (and optionally write) the error table of the built-in 2-D model against the shipped 2-D
RANS campaign, both transition settings, design and held-out parts, the same with
``coupling = "circulation"``, with ``section_data = "rans"`` and with ``coupling = "viscous"``, and the
moment budget term by term (README, "CFD against the built-in model"; the viscous setting builds a
table in 20-50 s a shape, about 7 min for the campaign). The numbers come from
:mod:`tailglide.aero.validation` and :mod:`tailglide.aero.moment_budget`, the code the tests use::

    python scripts/aero_error_table.py [--cases docs/data/cfd_16shapes_cases.csv] [--out table.md]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from tailglide.aero import moment_budget, validation

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=Path, default=ROOT / "docs" / "data" / "cfd_16shapes_cases.csv")
    parser.add_argument("--out", type=Path, default=None, help="also write the Markdown to this file")
    args = parser.parse_args(argv)
    sets = {t: validation.compare(args.cases, transition=t) for t in ("turbulent", "free")}
    coupled = {f"{t} + coupling": validation.compare(args.cases, transition=t, coupling="circulation")
               for t in ("turbulent", "free")}
    rans = {f"turbulent, rans sections{' + coupling' if c != 'none' else ''}":
            validation.compare(args.cases, transition="turbulent", coupling=c, section_data="rans")
            for c in ("none", "circulation")}
    viscous = {"turbulent, rans sections + viscous": validation.compare(
        args.cases, transition="turbulent", coupling="viscous", section_data="rans")}
    budgets = {c: moment_budget.budgets(args.cases, coupling=c) for c in ("none", "circulation")}
    rans_budgets = {f"rans sections, {c}": moment_budget.budgets(args.cases, coupling=c, section_data="rans")
                    for c in ("none", "circulation")}
    viscous_budgets = {"rans sections, viscous": moment_budget.budgets(args.cases, coupling="viscous",
                                                                       section_data="rans")}
    text = (validation.score_table(sets) + "\n\n" + validation.score_table(coupled) + "\n\n"
            + moment_budget.markdown_table(budgets) + "\n\n" + validation.score_table(rans) + "\n\n"
            + moment_budget.markdown_table(rans_budgets) + "\n\n" + validation.markdown_table(sets) + "\n\n"
            + validation.markdown_table({"turbulent + coupling": coupled["turbulent + coupling"]}) + "\n\n"
            + validation.markdown_table(rans) + "\n\n" + validation.score_table(viscous) + "\n\n"
            + moment_budget.markdown_table(viscous_budgets) + "\n\n" + validation.markdown_table(viscous) + "\n")
    print(text, end="")
    if args.out is not None:
        from tailglide.io import save_text

        save_text(args.out, text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
