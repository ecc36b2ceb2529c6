"""Reading genomes from the command line and from files (one comma-separated genome a line)."""

import sys

from gebt.errors import GebtError


def parse_genome(text, where="--genome"):
    """'3,14,15' -> [3, 14, 15]; a clear GebtError for anything that is not an integer."""
    parts = [p.strip() for p in text.replace(";", ",").split(",")]
    if parts and parts[-1] == "":
        parts = parts[:-1]
    codons = []
    for i, p in enumerate(parts, 1):
        try:
            codons.append(int(p))
        except ValueError:
            raise GebtError(f"{where}: codon {i} is not an integer: {p!r}") from None
    if not codons:
        raise GebtError(f"{where}: empty genome")
    return codons


def read_genomes(path):
    """Genomes from a file, or from standard input when path is '-'; blank lines and
    lines starting with '#' are skipped."""
    if path == "-":
        lines = sys.stdin.read().splitlines()
        name = "<stdin>"
    else:
        try:
            with open(path) as fh:
                lines = fh.read().splitlines()
        except OSError as exc:
            raise GebtError(f"cannot read genomes from {path}: {exc.strerror}") from None
        except UnicodeDecodeError:
            raise GebtError(f"cannot read genomes from {path}: not a text file") from None
        name = path
    genomes = []
    for n, line in enumerate(lines, 1):
        line = line.strip()
        if line and not line.startswith("#"):
            genomes.append(parse_genome(line.strip("[]"), where=f"{name}:{n}"))
    return genomes
