"""The package's layers: imports run downward only, no cycles, no overlong functions.

Every module of ``fuzzy_apf_nav`` and ``sim_world`` is parsed (not imported) and each of its
imports is read, at module level and inside functions alike. A module may import modules of
its own folder and of any folder of strictly lower rank (:data:`RANKS`); a few folders are also
barred from particular packages outright (:data:`FORBIDDEN`). Each failure lists its offenders.
"""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: A folder's rank: a module imports only its own folder and strictly lower ranks.
RANKS = {
    'fuzzy_apf_nav.basics': 0,
    'fuzzy_apf_nav.robot': 1,
    'fuzzy_apf_nav.method': 2,
    'fuzzy_apf_nav.ros': 2,
    'fuzzy_apf_nav.additions': 3,
    'sim_world': 3,
    'fuzzy_apf_nav.pipeline': 4,
    'fuzzy_apf_nav.nodes': 5,
    'fuzzy_apf_nav.reporting': 5,
    'fuzzy_apf_nav.harness': 6,
    'fuzzy_apf_nav.tuning': 7,
    'fuzzy_apf_nav.evaluation': 8,
    'fuzzy_apf_nav.cli': 9,
}

_PLUMBING = ('rclpy', '*_msgs', 'rcl_interfaces', 'sim_world', 'fuzzy_apf_nav.ros',
             'fuzzy_apf_nav.nodes')
_ABOVE_SIM = ('fuzzy_apf_nav.method', 'fuzzy_apf_nav.additions', 'fuzzy_apf_nav.pipeline',
              'fuzzy_apf_nav.nodes', 'fuzzy_apf_nav.harness', 'fuzzy_apf_nav.reporting',
              'fuzzy_apf_nav.tuning', 'fuzzy_apf_nav.evaluation')
#: Packages a folder never imports (``*_msgs`` stands for any message package).
FORBIDDEN = {
    'fuzzy_apf_nav.basics': _PLUMBING,
    'fuzzy_apf_nav.robot': _PLUMBING,
    'fuzzy_apf_nav.method': _PLUMBING,
    'fuzzy_apf_nav.additions': _PLUMBING,
    'fuzzy_apf_nav.pipeline': _PLUMBING,
    'sim_world': _ABOVE_SIM,
}

#: The longest a function or method may be, def line to last line.
MAX_FUNCTION_LINES = 60


def module_files():
    """Return ``{module name: path}`` of every module of fuzzy_apf_nav and sim_world."""
    modules = {}
    for package in ('fuzzy_apf_nav', 'sim_world'):
        for path in sorted((ROOT / package).rglob('*.py')):
            parts = list(path.relative_to(ROOT).with_suffix('').parts)
            if parts[-1] == '__init__':
                parts.pop()
            modules['.'.join(parts)] = path
    return modules


def _absolute(module, node):
    """Return the absolute name an ``ImportFrom`` node of ``module`` names."""
    if not node.level:
        return node.module or ''
    package = module.split('.')
    base = package[:len(package) - node.level]
    return '.'.join(base + ([node.module] if node.module else []))


def imported_names(module, path):
    """Return the names ``module`` imports (module level and inside functions), sorted."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(module, node)
            names.add(base)
            names.update(f'{base}.{alias.name}' for alias in node.names)
    return sorted(names)


def internal_imports(modules):
    """Return ``{module: set of the package's modules it imports}``."""
    return {module: {name for name in imported_names(module, path)
                     if name in modules and name != module}
            for module, path in modules.items()}


def folder(module):
    """Return the :data:`RANKS` key a module belongs to (None when none does)."""
    matches = [key for key in RANKS if module == key or module.startswith(key + '.')]
    return max(matches, key=len) if matches else None


def _matches(name, pattern):
    """Return True when the imported ``name`` is (inside) the package ``pattern``."""
    top = name.split('.')[0]
    if pattern == '*_msgs':
        return top.endswith('_msgs')
    return name == pattern or name.startswith(pattern + '.')


def find_cycles(graph):
    """Return the import cycles of ``graph``, each a list of modules (strongly connected)."""
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in sorted(graph.get(node, ())):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return cycles


def long_functions(paths, limit=MAX_FUNCTION_LINES):
    """Return ``'path:line name (N lines)'`` for each function longer than ``limit`` lines."""
    found = []
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                first = min([node.lineno] + [d.lineno for d in node.decorator_list])
                length = node.end_lineno - first + 1
                if length > limit:
                    found.append(f'{path.relative_to(ROOT)}:{node.lineno} {node.name} '
                                 f'({length} lines)')
    return found


def test_no_import_cycles():
    """No two modules import each other, directly or through others."""
    cycles = find_cycles(internal_imports(module_files()))
    assert not cycles, 'import cycles:\n' + '\n'.join(' <-> '.join(c) for c in cycles)


def test_imports_run_downward():
    """A module imports only its own folder and folders of strictly lower rank."""
    modules = module_files()
    offenders = []
    for module, targets in sorted(internal_imports(modules).items()):
        home = folder(module)
        for target in sorted(targets):
            there = folder(target)
            if home is None or there is None or there == home:
                continue
            if RANKS[there] >= RANKS[home]:
                offenders.append(f'{module} (rank {RANKS[home]}) imports {target} '
                                 f'(rank {RANKS[there]})')
    assert not offenders, 'upward or sideways imports:\n' + '\n'.join(offenders)


def test_forbidden_imports():
    """The method side never reaches ROS or the simulator; the simulator never the method."""
    offenders = []
    for module, path in sorted(module_files().items()):
        barred = FORBIDDEN.get(folder(module), ())
        for name in imported_names(module, path):
            hits = [p for p in barred if _matches(name, p)]
            if hits:
                offenders.append(f'{module} imports {name}')
    assert not offenders, 'forbidden imports:\n' + '\n'.join(sorted(set(offenders)))


def test_rank_table_covers_every_module():
    """Every module lies in a folder of the rank table (a new folder needs a rank)."""
    missing = [m for m in module_files() if folder(m) is None and m != 'fuzzy_apf_nav']
    assert not missing, 'modules without a rank:\n' + '\n'.join(missing)


def test_no_long_functions():
    """No function or method is longer than 60 lines (def line to last line)."""
    paths = sorted(list((ROOT / 'fuzzy_apf_nav').rglob('*.py'))
                   + list((ROOT / 'sim_world').rglob('*.py'))
                   + list((ROOT / 'launch').rglob('*.py')))
    found = long_functions(paths)
    assert not found, (f'functions longer than {MAX_FUNCTION_LINES} lines:\n'
                       + '\n'.join(found))
