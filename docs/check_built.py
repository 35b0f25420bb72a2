"""After ``sphinx-build``: the built site lists every CLI command, every
module of the package and every parameter field (``make docs`` runs it)."""
import html
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from conf import _public_modules  # noqa: E402

from wheelshimmy.cli import COMMANDS, build_parser  # noqa: E402
from wheelshimmy.params import DERIVED, FIELD_INFO  # noqa: E402


def _text(path: Path) -> str:
    return html.unescape(re.sub(r"<[^>]+>", " ", path.read_text(encoding="utf-8")))


def main(out: Path) -> int:
    build_parser()
    cli, api, glossary = (_text(out / name) for name in
                          ("cli.html", "_generated/api.html", "_generated/glossary.html"))
    usage = "".join(cli.split())          # the usage lines are split into spans
    missing = [f"command {name}" for name in COMMANDS if f"wheelshimmy{name}[-h]" not in usage]
    missing += [f"module {name}" for name in _public_modules() if name not in api]
    missing += [f"field {name}" for name in [*FIELD_INFO, *DERIVED]
                if not re.search(rf"\b{re.escape(name)}\b", glossary)]
    if missing:
        print(f"docs: missing from the built site: {', '.join(missing)}", file=sys.stderr)
        return 1
    print(f"docs: {len(COMMANDS)} commands, {len(_public_modules())} modules, "
          f"{len(FIELD_INFO) + len(DERIVED)} parameters in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1])))
