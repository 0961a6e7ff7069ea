"""``wingctl config``: write or show a wing configuration (TOML)."""

from __future__ import annotations

from pathlib import Path

from ._main import add_config, load_params


def register(sub) -> None:
    p = sub.add_parser("config", help="write the paper's wing as TOML, or show a configuration")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", metavar="FILE", help="write the paper's parameters to FILE")
    g.add_argument("--show", action="store_true", help="print every parameter with its unit")
    add_config(p, "configuration to show (with --show)")
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..params import WingParams

    if args.write:
        path = Path(args.write)
        if path.exists() and not args.force:
            raise FileExistsError(f"{path} exists; use --force to overwrite it")
        if args.config:
            raise ValueError("--config is only used with --show")
        WingParams().to_toml(path)
        print(path)
        return 0
    p = load_params(args.config)
    print(f"# {p.name}")
    for r in WingParams.describe():
        if r["name"] != "name":
            print(f"{r['name']:10s} = {getattr(p, r['name'])!r:<40} {r['unit']:<28} {r['source']}")
    return 0
