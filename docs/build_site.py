"""Build the documentation site from docs/ with mkdocs-material and an API reference from the
docstrings (mkdocstrings):

    pip install -e '.[docs]'
    python docs/build_site.py [--out site] [--strict]

The top level of the repository is fixed, so the mkdocs config is written here, into a
temporary folder outside docs/, and not kept as a file.
"""

import argparse
import pathlib
import subprocess
import sys
import tempfile

import yaml

DOCS = pathlib.Path(__file__).resolve().parent
ROOT = DOCS.parent

NAV = [
    {"Home": "index.md"},
    {"Using gebt": [{"From Python": "PYTHON.md"}, {"Configuration": "CONFIG.md"}, {"Clusters": "CLUSTER.md"}]},
    {"Model": [{"The model": "MODEL.md"}, {"World": "WORLD.md"}, {"Architecture": "ARCHITECTURE.md"}]},
    {"Results": [{"Results": "RESULTS.md"}, {"Performance": "PERFORMANCE.md"}, {"Testing": "TESTING.md"}, {"Reliability": "RELIABILITY.md"}]},
    {"API reference": [{"Overview": "api/index.md"}, {"Configs": "api/config.md"}, {"Trees": "api/trees.md"},
                       {"Grammatical evolution": "api/ge.md"}, {"Simulation": "api/sim.md"},
                       {"Evolution": "api/evolution.md"}, {"Experiments": "api/experiments.md"},
                       {"Analysis": "api/analysis.md"}]},
]


def source_tree(tmp):
    """The installed layout for griffe, which reads sources: gebt/ with kernels/ and analysis/
    inside it as gebt.kernels and gebt.analysis (symlinks; nothing is copied)."""
    pkg = pathlib.Path(tmp) / "src" / "gebt"
    pkg.mkdir(parents=True)
    for entry in (ROOT / "gebt").iterdir():
        (pkg / entry.name).symlink_to(entry)
    (pkg / "kernels").symlink_to(ROOT / "kernels")
    (pkg / "analysis").symlink_to(ROOT / "analysis")
    return pkg.parent


def config(out, src):
    return {
        "site_name": "gebt",
        "site_description": "GEESE-BT: evolving swarm behaviour trees with grammatical evolution, data-parallel in Taichi",
        "docs_dir": str(DOCS),
        "site_dir": str(out),
        "theme": {"name": "material", "features": ["navigation.sections", "content.code.copy"]},
        "nav": NAV,
        "exclude_docs": "build_site.py\nconfig.schema.json\n",
        "not_in_nav": "/index.md\n",
        "plugins": ["search", {"mkdocstrings": {"handlers": {"python": {
            "paths": [str(src)],
            "options": {"docstring_style": "google", "docstring_options": {"warn_missing_types": False},
                        "show_source": False, "members_order": "source",
                        "filters": ["!^_"], "show_root_heading": True, "heading_level": 2}}}}}],
        "markdown_extensions": ["admonition", "tables", "toc"],
        "validation": {"links": {"not_found": "warn", "anchors": "warn"}},
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "site"))
    ap.add_argument("--strict", action="store_true", help="warnings are errors (CI)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        cfg = pathlib.Path(tmp) / "mkdocs.yml"
        src = source_tree(tmp)
        cfg.write_text(yaml.safe_dump(config(pathlib.Path(args.out).resolve(), src), sort_keys=False))
        cmd = [sys.executable, "-m", "mkdocs", "build", "-f", str(cfg)] + (["--strict"] if args.strict else [])
        return subprocess.call(cmd)


if __name__ == "__main__":
    sys.exit(main())
