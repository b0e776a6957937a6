"""``python -m covder.tools.bench [options]``: the same as ``covder bench [options]``."""

from covder.tools.bench.command import main

raise SystemExit(main())
