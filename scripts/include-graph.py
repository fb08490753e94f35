#!/usr/bin/env python3
"""Checks the include graph between the project's modules from the #include lines.

Every file under a module's folder belongs to that module. An include names a module when it
is a public header ("levelset/<module>/...", "sfl/...") or resolves, relative to the including
file or to one of the viewer's include folders, to a file of another module. Violations:
  - an include of a module that is not below the includer in the layer order (an arrow that
    runs back up, or one between modules that must not know each other);
  - an include of another module's private file (anything outside its include/ folder).
Exits 1 and lists every violation.
  --dot             prints the module graph in Graphviz form;
  --mermaid         prints it as a Mermaid flowchart (what docs/architecture.md shows);
  --update-doc FILE rewrites the Mermaid block between the include-graph markers of FILE;
  --check-doc FILE  exits 1 if that block is not the current graph (the architecture_doc test).
Usage: scripts/include-graph.py [--dot | --mermaid | --update-doc FILE | --check-doc FILE]
"""
import os
import re
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

# module -> (folder, folders of its public headers)
MODULES = {
    "sfl": ("libsfl", ["libsfl/include"]),
    "base": ("levelset/base", ["levelset/base/include"]),
    "surfels": ("levelset/surfels", ["levelset/surfels/include"]),
    "numerics": ("levelset/numerics", ["levelset/numerics/include"]),
    "surfelgraph": ("levelset/surfelgraph", ["levelset/surfelgraph/include"]),
    "spheremap": ("levelset/spheremap", ["levelset/spheremap/include"]),
    "texturemap": ("levelset/texturemap", ["levelset/texturemap/include"]),
    "sfl2text": ("tools/sfl2text", []),
    "surfeltex": ("tools/surfeltex", ["tools/surfeltex"]),
    "viewer": ("plugin/host", ["plugin/host", "plugin"]),
    "texturemap-plugin": ("plugin/texturemap", ["plugin/texturemap"]),
}
# What each module may include besides itself: the layers below it.
ALLOWED = {
    "sfl": set(),
    "base": {"sfl"},
    "surfels": {"base", "sfl"},
    "numerics": {"base", "surfels"},
    "surfelgraph": {"base", "surfels"},
    "spheremap": {"base", "surfels", "numerics", "surfelgraph"},
    "texturemap": {"base", "surfels", "numerics", "surfelgraph", "spheremap", "sfl"},
    "sfl2text": {"sfl"},
    "surfeltex": {"base", "surfels", "numerics", "surfelgraph", "spheremap", "texturemap", "sfl"},
    "viewer": {"base", "surfels", "texturemap", "sfl"},  # texturemap: the textured splats' Jacobians
    "texturemap-plugin": {"viewer", "base", "surfels", "numerics", "surfelgraph", "spheremap", "texturemap", "sfl"},
}
# Layer names that public headers use in include paths.
PREFIXES = {"levelset/" + m + "/": m for m in ("base", "surfels", "numerics", "surfelgraph", "spheremap", "texturemap")}
PREFIXES["sfl/"] = "sfl"
# The viewer's plug-in interface lives beside the host.
EXTRA_FILES = {"plugin/toolplugin.h": "viewer"}

BEGIN_MARK = "<!-- include-graph:begin (scripts/include-graph.py --update-doc writes this block) -->"
END_MARK = "<!-- include-graph:end -->"

INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def module_of(relpath):
    if relpath in EXTRA_FILES:
        return EXTRA_FILES[relpath]
    for name, (folder, _) in MODULES.items():
        if relpath.startswith(folder + "/"):
            return name
    return None


def is_public(module, relpath):
    if relpath in EXTRA_FILES:
        return True
    return any(relpath.startswith(folder + "/") for folder in MODULES[module][1])


def resolve(includer, target):
    """The repository path an include resolves to, or None (a system or third-party header)."""
    for prefix, module in PREFIXES.items():
        if target.startswith(prefix):
            for folder in MODULES[module][1]:
                candidate = os.path.join(folder, target)
                if os.path.exists(os.path.join(ROOT, candidate)):
                    return candidate
            return os.path.join(MODULES[module][1][0], target)
    module = module_of(includer)
    folders = [os.path.dirname(includer)]
    if module is not None:
        folders += MODULES[module][1] + [MODULES[module][0] + "/src"]
        # the modules the includer may see put their include folders on its path
        for other in ALLOWED[module]:
            folders += MODULES[other][1]
    for folder in folders:
        candidate = os.path.normpath(os.path.join(folder, target))
        if os.path.exists(os.path.join(ROOT, candidate)):
            return candidate
    return None


def sources():
    for name, (folder, _) in MODULES.items():
        for dirpath, _, files in os.walk(os.path.join(ROOT, folder)):
            for f in sorted(files):
                if f.endswith((".h", ".hpp", ".cpp", ".cc")):
                    yield os.path.relpath(os.path.join(dirpath, f), ROOT)
    for f in EXTRA_FILES:
        yield f


def mermaid(edges):
    """The module graph as a Mermaid flowchart, arrows from includer to included, the layer
    order top to bottom (programs first, the vocabulary last)."""
    lines = ["```mermaid", "flowchart TD"]
    for a, b in sorted(edges):
        lines.append(f"  {node(a)} --> {node(b)}")
    lines.append("```")
    return "\n".join(lines)


def node(name):
    ident = name.replace("-", "_")
    return f'{ident}["{name}"]'


def doc_with_graph(path, edges):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    begin, end = text.find(BEGIN_MARK), text.find(END_MARK)
    if begin < 0 or end < begin:
        raise SystemExit(f"{path}: no include-graph markers ({BEGIN_MARK} ... {END_MARK})")
    return text, text[:begin] + BEGIN_MARK + "\n" + mermaid(edges) + "\n" + text[end:]


def option_value(flag):
    args = sys.argv[1:]
    if flag not in args:
        return None
    index = args.index(flag)
    if index + 1 >= len(args):
        raise SystemExit(f"include-graph: {flag} needs a file")
    return os.path.join(ROOT, args[index + 1]) if not os.path.isabs(args[index + 1]) else args[index + 1]


def main():
    violations = []
    edges = set()
    for path in sorted(set(sources())):
        module = module_of(path)
        with open(os.path.join(ROOT, path), encoding="utf-8", errors="replace") as text:
            for number, line in enumerate(text, 1):
                match = INCLUDE.match(line)
                if not match:
                    continue
                target = resolve(path, match.group(2))
                if target is None:
                    continue
                other = module_of(target)
                if other is None or other == module:
                    continue
                edges.add((module, other))
                where = f"{path}:{number}: {module} includes {match.group(2)}"
                if other not in ALLOWED[module]:
                    violations.append(f"{where}: {other} is not below {module}")
                elif not is_public(other, target):
                    violations.append(f"{where}: a private file of {other}")
    if "--dot" in sys.argv[1:]:
        print("digraph modules {\n  rankdir=BT;")
        for a, b in sorted(edges):
            print(f'  "{a}" -> "{b}";')
        print("}")
    if "--mermaid" in sys.argv[1:]:
        print(mermaid(edges))
    update, check = option_value("--update-doc"), option_value("--check-doc")
    if update:
        _, text = doc_with_graph(update, edges)
        with open(update, "w", encoding="utf-8") as f:
            f.write(text)
    if check:
        old, new = doc_with_graph(check, edges)
        if old != new:
            print(f"{check}: the include graph is not the current one; run "
                  f"scripts/include-graph.py --update-doc {os.path.relpath(check, ROOT)}", file=sys.stderr)
            return 1
    for v in violations:
        print(v, file=sys.stderr)
    if violations:
        print(f"include-graph: {len(violations)} include(s) against the layer order", file=sys.stderr)
        return 1
    if not any(flag in sys.argv[1:] for flag in ("--dot", "--mermaid")):
        print(f"include-graph: {len(edges)} module dependencies, all down the layer order, no private header")
    return 0


if __name__ == "__main__":
    sys.exit(main())
