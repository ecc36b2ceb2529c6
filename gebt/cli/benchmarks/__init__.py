"""One module per ``gebt bench`` target; each defines ``HELP``, ``run(json_output) -> object``."""
