"""Reading genomes from the command line and from files (one comma-separated genome a line)."""


from gebt.errors import GebtError, read_text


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
    lines = read_text(path, "genomes file", missing=f"cannot read genomes from {path}: no such file").splitlines()
    name = "<stdin>" if path == "-" else path
    genomes = []
    for n, line in enumerate(lines, 1):
        line = line.strip()
        if line and not line.startswith("#"):
            genomes.append(parse_genome(line.strip("[]"), where=f"{name}:{n}"))
    return genomes
