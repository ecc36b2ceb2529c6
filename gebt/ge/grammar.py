"""Grammars in PonyGE2's BNF syntax: loading, validation, analysis and mapping tables.

Syntax (PonyGE2's, so users can bring their PonyGE2 grammars)::

    # a comment, to the end of the line (outside quotes)
    <s>    ::= <cf>                       the first rule is the start
    <cf>   ::= <seq> | "x|y" | 'a<b'      alternatives; quoted terminals may hold | < #
    <seq>  ::= Sequence(<cf> <cf>)        bare text is a terminal too, spaces included
             | GE_RANGE:3                 shorthand for the alternatives 0 | 1 | 2

A rule runs until the next ``<name> ::=``, so alternatives may span lines. As in PonyGE2,
the terminal text between two non-terminals of an alternative forms one terminal symbol and
the ends of an alternative are stripped of bare whitespace.
"""

import dataclasses
import difflib
import importlib.resources
import math
import pathlib
import re
import warnings

import numpy as np

from gebt.errors import GrammarError, read_text
from gebt.kernels.bytecode import ACTIONS, BEHAVIOURS

SHIPPED = ("bt", "sf", "ct", "nm", "ppa_foraging", "ppa_nest", "ppa_transport")
UNREACHABLE = 10**9  # min_depth of a rule that can never terminate
MOST_ACTIONS_DEPTH = 16  # the analysis tabulates most_actions up to this max_depth

_TOKEN = re.compile(
    r"""(?P<comment>\#[^\n]*)
      | (?P<rulestart><[^<>|\s]+>)(?=[ \t]*::=)
      | (?P<define>::=)
      | (?P<nt><[^<>|\s]+>)
      | (?P<bar>\|)
      | (?P<quoted>'[^'\n]*'|"[^"\n]*")
      | (?P<text>[^<|'"\#]+|<)
    """,
    re.VERBOSE,
)
# A behaviour word inside a terminal, which may glue it to what follows with an underscore (the
# authors' grammars write ``MoveTowards_<sobjects>``): letters and digits only.
_BEHAVIOUR_PART = re.compile(r"[A-Za-z0-9]+")


@dataclasses.dataclass(frozen=True)
class Symbol:
    """One symbol of an alternative: a non-terminal (``nt``) or a terminal's text."""

    text: str
    nt: bool


@dataclasses.dataclass(frozen=True)
class Rule:
    name: str
    choices: tuple  # of tuples of Symbol
    line: int


class Grammar:
    """A validated grammar with its analysis and the integer tables the batched mapper uses.

    Attributes: ``name``, ``source``, ``start`` (the first rule's name), ``rules``
    (name -> Rule, in file order), ``recursive`` (rules that can derive themselves),
    ``min_depth`` (name -> fewest derivation levels to all terminals, the rule's own level and
    the terminals' included), ``behaviours`` (behaviour names the grammar can produce),
    ``unreachable`` (rules the start can never reach).
    """

    def __init__(self, rules, name="<string>", source="<string>"):
        self.name, self.source = name, source
        self.rules = rules
        self.start = next(iter(rules))
        self._check_references()
        self.min_depth = _min_depths(rules)
        for rule in rules.values():
            if self.min_depth[rule.name] >= UNREACHABLE:
                raise GrammarError(f"rule {rule.name} can never terminate", source, rule.line)
        self.reachable = _reachable(rules, self.start)
        self.unreachable = [n for n in rules if n not in self.reachable]
        self.recursive = sorted(n for n in rules if n in _reaches(rules, n, include_self=False))
        self.behaviours = sorted(
            {w for n in self.reachable for alt in rules[n].choices for w in _words(alt)} & set(BEHAVIOURS),
            key=BEHAVIOURS.index,
        )
        self._build_tables()

    # -- validation and analysis -------------------------------------------------------------

    def _check_references(self):
        for rule in self.rules.values():
            for alt in rule.choices:
                for sym in alt:
                    if sym.nt and sym.text not in self.rules:
                        close = difflib.get_close_matches(sym.text, list(self.rules), n=1)
                        hint = f" (did you mean {close[0]}?)" if close else ""
                        raise GrammarError(
                            f"undefined non-terminal {sym.text} in rule {rule.name}{hint}", self.source, rule.line
                        )

    def warnings(self):
        """Human-readable warnings (the grammar is usable despite them)."""
        return [
            f"{self.source}:{self.rules[n].line}: rule {n} is unreachable from the start rule {self.start}"
            for n in self.unreachable
        ]

    def analysis(self):
        """A JSON-able summary: rules, alternatives, recursion, minimum depths, behaviours."""
        return {
            "name": self.name,
            "source": self.source,
            "start": self.start,
            "rules": {
                n: {
                    "alternatives": len(r.choices),
                    "recursive": n in self.recursive,
                    "min_depth": self.min_depth[n],
                    "reachable": n in self.reachable,
                }
                for n, r in self.rules.items()
            },
            "recursive": self.recursive,
            "unreachable": self.unreachable,
            "behaviours": self.behaviours,
            "min_start_depth": self.min_depth[self.start],
            "most_actions": {str(d): self.most_actions(d) for d in range(self.min_depth[self.start], MOST_ACTIONS_DEPTH + 1)},
            "warnings": self.warnings(),
        }

    def most_actions(self, max_depth):
        """The most action leaves one derivation valid at ``max_depth`` can spell (levels counted
        as the mapper counts them: the start rule is level 1, terminals included), or -1 when
        nothing can be derived that shallow. Under the paper's grammar this is what bounds an
        evolved tree's size: at depth 10 no tree holds more than 3 actions.

        PonyGE2's mapper checks the depth before it pops each symbol, so the last symbol popped,
        the derivation's rightmost leaf, may lie one level deeper than ``max_depth``
        (``gebt.ge.mapper``): every other symbol lies within it. ``tail`` tables hold the best
        of a rule whose rightmost leaf is that last one."""
        below = {n: -1 for n in self.rules}  # the rules' best one level further down
        # One level below the limit only the last pop can lie, and only a rule with an empty
        # alternative leaves nothing to pop after itself there.
        tail = {n: (0 if any(not alt for alt in rule.choices) else -1) for n, rule in self.rules.items()}
        for level in range(max_depth, 0, -1):
            # A terminal sits one level below its rule: at the last level none fits, except as
            # the last pop.
            below, tail = (
                {n: max(self._alt_actions(alt, below, None, level < max_depth) for alt in rule.choices)
                 for n, rule in self.rules.items()},
                {n: max(self._alt_actions(alt, below, tail, level < max_depth) for alt in rule.choices)
                 for n, rule in self.rules.items()},
            )
        return tail[self.start]  # >= below[start]: the last pop's extra level only adds room

    @staticmethod
    def _alt_actions(alt, below, tail, terminals_fit):
        """Actions one alternative spells with its non-terminals one level down (``below``), or
        -1 when a symbol cannot be derived there. With ``tail`` (the rules' best one level down
        as the derivation's last part), its last symbol is the derivation's rightmost: a
        terminal there fits even one level below the limit."""
        total = 0
        for k, sym in enumerate(alt):
            last = tail is not None and k == len(alt) - 1
            if sym.nt:
                got = (tail if last else below)[sym.text]
            else:
                got = sum(w in ACTIONS for w in _BEHAVIOUR_PART.findall(sym.text)) if terminals_fit or last else -1
            if got < 0:
                return -1
            total += got
        return total

    # -- tables for the mapper and the initialiser ---------------------------------------------

    def _build_tables(self):
        """Flatten the rules into integer arrays (rule 0 is the start).

        For each production p (rule r's alternatives are p = rule_offset[r] + choice):
        ``prod_nts[p, j]`` its non-terminals in *reverse* order (ready to push, -1 padded),
        ``prod_nt_count[p]``, ``prod_push[p, :prod_push_len[p]]`` all its symbols in reverse
        order (terminals as ``-(index in terminals) - 1``), ``prod_behaviours[p]`` a bit mask
        over BEHAVIOURS of the behaviour names its terminals spell, and ``prod_min_depth[p]``.
        """
        names = list(self.rules)
        self.rule_names = names
        self.rule_id = {n: i for i, n in enumerate(names)}
        self.n_choices = np.array([len(self.rules[n].choices) for n in names], np.int64)
        self.rule_offset = np.concatenate([[0], np.cumsum(self.n_choices)[:-1]]).astype(np.int64)
        prods = [alt for n in names for alt in self.rules[n].choices]
        self.productions = prods
        width = max(1, max(sum(s.nt for s in alt) for alt in prods))
        self.max_nts = width
        self.prod_nts = np.full((len(prods), width), -1, np.int64)
        self.prod_nt_count = np.zeros(len(prods), np.int64)
        self.prod_behaviours = np.zeros(len(prods), np.int64)
        self.prod_min_depth = np.zeros(len(prods), np.int64)
        for p, alt in enumerate(prods):
            nts = [self.rule_id[sym.text] for sym in alt if sym.nt]
            k = len(nts)
            self.prod_nt_count[p] = k
            self.prod_nts[p, :k] = nts[::-1]
            mask = 0
            for w in _words(alt):
                if w in BEHAVIOURS:
                    mask |= 1 << BEHAVIOURS.index(w)
            self.prod_behaviours[p] = mask
            self.prod_min_depth[p] = _alt_depth(alt, self.min_depth)
        # Codons matter only modulo every rule's alternative count: reduce by their lcm.
        modulus = math.lcm(*(int(c) for c in self.n_choices))
        self.codon_modulus = modulus if modulus < 2**31 else None
        self.prod_dtype = np.int16 if len(prods) < 2**15 else np.int32
        # The compiled loops (gebt.ge.loops) push a production's symbols, reversed: rule ids
        # >= 0, terminal t (of the sorted distinct terminal texts) as -(t + 1).
        self.terminals = sorted({s.text for alt in prods for s in alt if not s.nt})
        term_id = {t: i for i, t in enumerate(self.terminals)}
        self.prod_push = np.zeros((len(prods), max(1, max(len(alt) for alt in prods))), np.int64)
        self.prod_push_len = np.array([len(alt) for alt in prods], np.int64)
        for p, alt in enumerate(prods):
            syms = [self.rule_id[s.text] if s.nt else -(term_id[s.text] + 1) for s in alt][::-1]
            self.prod_push[p, : len(syms)] = syms

    def production(self, rule, choice):
        """The symbols of alternative ``choice`` of rule ``rule`` (a name or an id)."""
        name = rule if isinstance(rule, str) else self.rule_names[rule]
        return self.rules[name].choices[choice]

    def __repr__(self):
        return f"Grammar({self.name!r}, {len(self.rules)} rules, start {self.start})"


def _words(alt):
    # Split on underscores too: the authors' grammars glue a behaviour to its object
    # (``MoveTowards_<sobjects>``), and no behaviour name holds one.
    return [w for s in alt if not s.nt for w in _BEHAVIOUR_PART.findall(s.text)]


def _alt_depth(alt, depth):
    # Levels below the rule: terminals sit one level down, non-terminals need their own depth.
    below = [depth[s.text] if s.nt else 1 for s in alt]
    return 1 + max(below)


def _min_depths(rules):
    depth = {n: UNREACHABLE for n in rules}
    changed = True
    while changed:
        changed = False
        for n, rule in rules.items():
            best = min(_alt_depth(alt, depth) for alt in rule.choices)
            if best < depth[n]:
                depth[n], changed = best, True
    return {n: (d if d < UNREACHABLE else UNREACHABLE) for n, d in depth.items()}


def _reaches(rules, start, include_self=True):
    seen, todo = set(), [start] if include_self else [s.text for alt in rules[start].choices for s in alt if s.nt]
    while todo:
        n = todo.pop()
        if n in seen:
            continue
        seen.add(n)
        todo.extend(s.text for alt in rules[n].choices for s in alt if s.nt)
    return seen


def _reachable(rules, start):
    return _reaches(rules, start)


# -- parsing -----------------------------------------------------------------------------------


def _unescape(text):
    return text.encode().decode("unicode_escape") if "\\" in text else text


def parse_grammar(text, name="<string>", source="<string>"):
    """Parse BNF text into a validated Grammar; raises GrammarError naming source and line."""
    rules = {}
    current = None  # [name, line, alternatives(list of list of (kind, text, line))]
    line = 1

    def finish(rule):
        if rule is None:
            return
        rname, rline, alts = rule
        choices = []
        for aline, alt in alts:
            if not alt:
                raise GrammarError(f"empty alternative in rule {rname}", source, aline)
            choices.extend(_alternative(alt, rname, source, aline))
        if rname in rules:
            raise GrammarError(f"rule {rname} is defined twice (first at line {rules[rname].line})", source, rline)
        rules[rname] = Rule(rname, tuple(choices), rline)

    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:  # an unmatched quote
            raise GrammarError("unterminated quoted terminal", source, line)
        kind, value = m.lastgroup, m.group()
        if kind == "rulestart":
            finish(current)
            current = [value, line, [(line, [])]]
            # skip the ::= that the look-ahead saw
            m2 = re.compile(r"[ \t]*::=").match(text, m.end())
            pos = m2.end()
            line += value.count("\n")
            continue
        if kind == "comment":
            pass
        elif current is None:
            if value.strip():
                raise GrammarError(f"text before the first rule: {value.strip()[:30]!r}", source, line)
        elif kind == "define":
            raise GrammarError(f"'::=' outside a rule definition in rule {current[0]}", source, line)
        elif kind == "bar":
            current[2].append((line, []))
        else:
            piece = (kind, value, line)
            if kind == "text" and not current[2][-1][1] and not value.strip():
                pass  # leading whitespace of an alternative
            else:
                current[2][-1][1].append(piece)
        line += value.count("\n")
        pos = m.end()
    finish(current)
    if not rules:
        raise GrammarError("no rules found", source, None)
    return Grammar(rules, name=name, source=source)


def _alternative(pieces, rname, source, line):
    """One parsed alternative -> a list of choices (GE_RANGE expands to several)."""
    # Strip bare whitespace at the ends, as PonyGE2 strips each production.
    while pieces and pieces[-1][0] == "text" and not pieces[-1][1].strip():
        pieces = pieces[:-1]
    if not pieces:
        raise GrammarError(f"empty alternative in rule {rname}", source, line)
    first = pieces[0]
    if first[0] == "text":
        pieces = [("text", first[1].lstrip(), first[2])] + pieces[1:]
    last = pieces[-1]
    if last[0] == "text":
        pieces = pieces[:-1] + [("text", last[1].rstrip(), last[2])]
    if len(pieces) == 1 and pieces[0][0] == "text" and pieces[0][1].startswith("GE_RANGE:"):
        arg = pieces[0][1][len("GE_RANGE:"):]
        if not arg.isdigit() or int(arg) < 1:
            raise GrammarError(f"GE_RANGE needs a positive integer, got {arg!r} in rule {rname}", source, pieces[0][2])
        return [(Symbol(str(i), False),) for i in range(int(arg))]
    symbols, run = [], None
    for kind, value, _ in pieces:
        if kind == "nt":
            if run is not None:
                symbols.append(Symbol(run, False))
                run = None
            symbols.append(Symbol(value, True))
        else:
            raw = value[1:-1] if kind == "quoted" else " ".join(value.split("\n"))
            try:
                text = _unescape(raw)
            except UnicodeDecodeError as exc:  # a lone or broken escape, e.g. a backslash at the end
                raise GrammarError(f"bad escape {raw!r} in rule {rname} ({exc.reason})", source, line) from None
            run = text if run is None else run + text
    if run is not None:
        symbols.append(Symbol(run, False))
    return [tuple(symbols)]


def load_grammar(name_or_path):
    """A shipped grammar by name (``bt``, ``sf``, ``ct``, ``nm``) or a BNF file by path."""
    if isinstance(name_or_path, Grammar):
        return name_or_path
    key = str(name_or_path)
    if key in SHIPPED:
        text = importlib.resources.files("gebt").joinpath("grammars", f"{key}.bnf").read_text()
        return parse_grammar(text, name=key, source=f"{key}.bnf")
    path = pathlib.Path(key)
    text = read_text(path, "grammar", missing=f"unknown grammar {key!r}: not one of {', '.join(SHIPPED)} and no such file")
    grammar = parse_grammar(text, name=path.stem, source=str(path))
    for w in grammar.warnings():
        warnings.warn(w, stacklevel=2)
    return grammar
