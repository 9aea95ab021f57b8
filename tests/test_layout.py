"""The layout's import rules, read from every module's imports.

Each module belongs to one part: ``shared`` (the contract, the bus, the
stores), ``quiz`` (the question banks and answer parsing, no bus), one bus
``service`` (``services/<name>/``), one ``tool`` a person runs
(``services/tools/<name>/``, or a helper module that tools share,
``services/tools/<name>.py``) or the ``cli``. The rules below say which part
may not import which; "another service" means any service but the module's own.

Between tools: a tool may use another tool's modules that are named for what
they do (``report.render``, ``student.scenario``, the shared
``classroom``), never its ``__main__`` (that tool's command line: options,
process set-up) nor a private ``_module``.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = {"shared": "heedful.shared", "services": "heedful.services", "quiz": "heedful.quiz"}

#: (importing part, part or module it may not import, why)
RULES: list[tuple[str, str, str]] = [
    ("service", "another service", "a service talks to another over the bus, never by import"),
    ("service", "tool", "tools may import services, never the reverse"),
    ("service", "cli", "the console script sits above everything"),
    ("shared", "service", "shared code is below every service"),
    ("shared", "tool", "shared code is below every tool"),
    ("shared", "cli", "shared code is below the console script"),
    ("shared", "quiz", "shared code is below the quiz library (the quiz library imports shared)"),
    ("tool", "another tool's entry",
     "a tool uses another tool through a module named for what it does, never its __main__ or a _private module"),
    ("quiz", "service", "the quiz library is below every service"),
    ("quiz", "tool", "the quiz library is below every tool"),
    ("quiz", "heedful.shared.bus", "the quiz library has no bus"),
    ("quiz", "heedful.shared.service", "the quiz library has no bus"),
    ("quiz", "zenoh", "the quiz library has no bus"),
]


def part_of(module: str) -> tuple[str, str]:
    """(part, name) of a heedful module; ("external", top package) for anything else."""
    pieces = module.split(".")
    if pieces[:2] == ["heedful", "shared"]:
        return "shared", "shared"
    if pieces[:2] == ["heedful", "quiz"]:
        return "quiz", "quiz"
    if pieces[:3] == ["heedful", "services", "tools"] and len(pieces) > 3:
        return "tool", pieces[3]
    if pieces[:3] == ["heedful", "services", "cli"]:
        return "cli", "cli"
    if pieces[:2] == ["heedful", "services"] and len(pieces) > 2 and pieces[2] != "tools":
        return "service", pieces[2]
    return "external", pieces[0]


def module_name(path: Path) -> str:
    """``services/quiz/flow.py`` -> ``heedful.services.quiz.flow``."""
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join([FOLDERS[parts[0]], *parts[1:]])


def imports(module: str, source: str, *, package: bool = False) -> list[list[str]]:
    """Every import statement of ``source``, each as the modules it may load, relative imports resolved.

    ``from a.b import c`` may load ``a.b`` or ``a.b.c`` (a submodule), so both are listed.
    """
    found: list[list[str]] = []
    base = module.split(".") if package else module.split(".")[:-1]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [[alias.name] for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = base[: len(base) - node.level + 1]
                target = ".".join(anchor + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append([target, *(f"{target}.{alias.name}" for alias in node.names)])
    return found


def broken(importer: str, imported: str) -> list[str]:
    """The rules (their reasons) that ``importer`` importing ``imported`` breaks."""
    (who, own), (what, name) = part_of(importer), part_of(imported)
    out = []
    for rule_who, forbidden, why in RULES:
        if who != rule_who:
            continue
        if forbidden == "another service":
            hit = what == "service" and name != own
        elif forbidden == "another tool's entry":
            hit = what == "tool" and name != own and any(p == "__main__" or p.startswith("_") for p in imported.split(".")[4:])
        elif forbidden in ("service", "tool", "cli", "shared", "quiz"):
            hit = what == forbidden
        else:
            hit = imported == forbidden or imported.startswith(forbidden + ".")
        if hit:
            out.append(why)
    return out


def violations(sources: dict[str, tuple[str, bool]]) -> list[str]:
    """One line per import statement and rule it breaks, in ``{module: (source, is_package)}``."""
    out: set[str] = set()
    for module, (source, package) in sorted(sources.items()):
        for statement in imports(module, source, package=package):
            for imported in statement:
                out.update(f"{module} imports {statement[0]}: {why}" for why in broken(module, imported))
    return sorted(out)


def tree() -> dict[str, tuple[str, bool]]:
    """Every module of the package, by name."""
    found = {}
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*.py")):
            found[module_name(path)] = (path.read_text(), path.name == "__init__.py")
    return found


def test_no_import_crosses_the_layout() -> None:
    sources = tree()
    assert len(sources) > 50, "the walk found too few modules"
    problems = violations(sources)
    assert not problems, "\n".join(problems)


def test_each_rule_catches_its_forbidden_import() -> None:
    """The checker itself: one forbidden import per rule is reported, allowed ones are not."""
    cases = {
        "heedful.services.quiz.x": "from heedful.services.gateway import prompt",
        "heedful.services.gateway.x": "from ..tools.eval import judge",
        "heedful.services.marty.x": "import heedful.services.cli",
        "heedful.shared.x": "from heedful.services.logger import recorder",
        "heedful.shared.y": "from heedful.services.tools.report import render",
        "heedful.shared.z": "from heedful.services import cli",
        "heedful.shared.q": "from heedful.quiz.answers import parse",
        "heedful.services.tools.demo.x": "from heedful.services.tools.access.__main__ import profile",
        "heedful.quiz.x": "from heedful.services.quiz.flow import QuizFlow",
        "heedful.quiz.y": "from heedful.services.tools.student.scenario import load_scenario",
        "heedful.quiz.z": "from heedful.shared.bus import Bus",
        "heedful.quiz.w": "from heedful.shared.service import Service",
        "heedful.quiz.v": "import zenoh",
    }
    found = violations({module: (source, False) for module, source in cases.items()})
    assert len(found) == len(RULES), "\n".join(found)
    assert {line.split(" imports ")[0] for line in found} == set(cases)
    allowed = {
        "heedful.services.quiz.y": "from heedful.quiz.engine import QuizEngine\nfrom .flow import QuizFlow",
        "heedful.services.tools.eval.y": "from heedful.services.gateway.responder import Responder",
        "heedful.services.tools.demo.y": "from ..student.scenario import load_scenario",
        "heedful.services.tools.dashboard.y": "from ..classroom import Classroom\nfrom ..report.render import render",
        "heedful.services.tools.access.y": "from .__main__ import profile\nfrom ._rules import x",
        "heedful.quiz.u": "from heedful.shared import messages\nfrom .answers import parse",
    }
    assert violations({module: (source, False) for module, source in allowed.items()}) == []


# size -------------------------------------------------------------------------------

#: The longest a function may be outside tests, in lines (its signature and docstring included).
MAX_FUNCTION_LINES = 60
#: Functions allowed past it, each with the reason it stays whole ("module:function": reason).
LONG_FUNCTIONS: dict[str, str] = {
    "heedful.services.gateway.backend:Backend.complete": "one streamed HTTP call: the request, the stream loop and the "
    "mapping of each httpx failure to an LLMError read best in one place (a third of it is its docstring)",
    "heedful.shared.checker.arithmetic:read": "one fixed-point loop of token rewrites (products, place value, sums) that "
    "must run in a set order until nothing changes; each rewrite could become a function of its own (left to its owner)",
    "heedful.services.tools.report.story:tell": "one pass over a session's records in log order, whose branches share the "
    "state that joins them (the question a result marks, the turn a reply answers, the trigger a say speaks to); split, "
    "that state would travel through every piece (a class with a method per kind is the next step)",
    "heedful.services.tools.report.figures:_gather": "one flat branch per message kind of a session record, no nesting: split "
    "up it would be a dispatch table of one-line functions",
}


def long_functions(sources: dict[str, tuple[str, bool]], limit: int = MAX_FUNCTION_LINES) -> dict[str, int]:
    """``{"module:Class.function": lines}`` for every function longer than ``limit`` lines."""
    found: dict[str, int] = {}

    def visit(module: str, node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = f"{prefix}{child.name}"
                start = min([child.lineno, *(d.lineno for d in child.decorator_list)])
                if child.end_lineno - start + 1 > limit:
                    found[f"{module}:{name}"] = child.end_lineno - start + 1
                visit(module, child, f"{name}.")
            elif isinstance(child, ast.ClassDef):
                visit(module, child, f"{prefix}{child.name}.")

    for module, (source, _package) in sources.items():
        visit(module, ast.parse(source), "")
    return found


def test_no_function_outside_tests_is_longer_than_sixty_lines_unless_listed_with_a_reason() -> None:
    found = long_functions(tree())
    unlisted = {name: lines for name, lines in found.items() if name not in LONG_FUNCTIONS}
    assert not unlisted, "split these, or list them in LONG_FUNCTIONS with a reason: " + ", ".join(
        f"{name} ({lines} lines)" for name, lines in sorted(unlisted.items()))
    # An entry whose function was since split hides nothing; it is named here to be taken out.
    for name in sorted(set(LONG_FUNCTIONS) - set(found)):
        print(f"{name} is no longer past {MAX_FUNCTION_LINES} lines: take it out of LONG_FUNCTIONS")


def test_the_length_check_sees_nested_functions_and_methods() -> None:
    body = "\n".join(f"    x{i} = {i}" for i in range(70))
    source = f"class A:\n    def short(self):\n        pass\n    def long(self):\n{body.replace('    ', '        ')}\n" \
             f"def outer():\n    def inner():\n{body.replace('    ', '        ')}\n    return inner\n"
    assert long_functions({"heedful.shared.x": (source, False)}) == {"heedful.shared.x:A.long": 71, "heedful.shared.x:outer": 73,
                                                                     "heedful.shared.x:outer.inner": 71}
