"""Griffe extensions for the docs build (mkdocs.yml): Sphinx roles as inline code, and functions
that share their module's name.

SphinxRoles —
The docstrings are Google-style with a few reStructuredText habits that Markdown would show
verbatim: ``:func:`locodyn.simulate``` becomes `` `locodyn.simulate` ``, ``:class:`~locodyn.Model```
becomes `` `Model` `` (the ``~`` keeps the last component, as Sphinx does), ``:meth:`text <target>```
becomes `` `text` ``; and a paragraph ending in ``::`` (an rST literal block follows) ends in ``:``.
The docstrings themselves are left as they are (they read well in ``help()``).

ShadowedModules — ``locodyn/algorithms/__init__.py`` does ``from locodyn.algorithms.rnea import
rnea``: at run time ``locodyn.algorithms.rnea`` (and so ``locodyn.rnea``) is the function, but
griffe's static view keeps the submodule of that name, and the API page would show the module.
After the package is loaded, each such name is made an alias of the function, as Python has it.
"""

from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|data|attr|exc|obj|const):`([^`]+)`")
LITERAL_INTRO = re.compile(r"(?<=\S)::$", re.MULTILINE)


def _role(match: re.Match) -> str:
    text = match.group(1).strip()
    explicit = re.fullmatch(r"(.+?)\s*<[^>]+>", text)
    if explicit:
        text = explicit.group(1)
    elif text.startswith("~"):
        text = text[1:].rsplit(".", 1)[-1]
    return f"`{text.lstrip('.')}`"


def markdown(text: str) -> str:
    return LITERAL_INTRO.sub(":", ROLE.sub(_role, text))


class SphinxRoles(griffe.Extension):
    def on_instance(self, *, obj, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = markdown(obj.docstring.value)


class ShadowedModules(griffe.Extension):
    def on_package(self, *, pkg, **kwargs) -> None:
        functions = {}  # the shadowed submodule's path -> the function Python binds to that name
        modules = [pkg]
        while modules:
            module = modules.pop()
            for name, path in module.imports.items():
                member = module.members.get(name)
                if member is None or member.is_alias or not member.is_module:
                    continue
                inner = path[len(member.path) + 1:] if path.startswith(member.path + ".") else None
                if inner and inner in member.members:
                    functions[member.path] = member.members[inner]
                    module.members[name] = griffe.Alias(name, functions[member.path], parent=module)
            modules.extend(m for m in module.members.values() if not m.is_alias and m.is_module)
        # aliases elsewhere (locodyn.rnea) that were already resolved to the submodule
        modules = [pkg]
        while modules:
            module = modules.pop()
            for member in module.members.values():
                if member.is_alias and member.target_path in functions:
                    member.target = functions[member.target_path]
                elif not member.is_alias and member.is_module:
                    modules.append(member)
