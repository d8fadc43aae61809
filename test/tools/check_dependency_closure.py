#!/usr/bin/env python3
"""Fails when the package uses something that package.xml does not declare.

package.xml is the one list of dependencies (rosdep keys); rosdep/debian.yaml maps each key to
its Debian packages and scripts/install_deps.sh installs them. This check finds what the code
uses, finds the Debian package that provides it on this machine, and requires a declared key
of the right type whose Debian packages include that one:
  - every Python module imported by a .py file of the repository (ast; stdlib and the
    repository's own modules aside), resolved to its file and `dpkg -S`;
  - every find_package / find_dependency and pkg-config module of the CMake files, resolved to
    its CMake config file or .pc file and `dpkg -S` (CMake's own modules: the explicit map
    CMAKE_MODULE_PROVIDER);
  - every node of the launch and rostest files (`pkg=`, `$(find pkg)`): the ROS package is the
    key, and its executable's Debian package must be among the key's packages;
  - every command the shell scripts run, unless the base system provides it (priority
    required or important).
The type matters: the demo installs without test dependencies, so what the build, the launch
files and the demo scripts use must be a build or run dependency. A usage under test/ or fuzz/
(or a script named *test* or *fuzz*), or a benchmark script under bench/ (run after the full
install_deps.sh, as the tests are), may use any declared key.

  check_dependency_closure.py SOURCE_DIR                  the check; exit 1 on a gap
  check_dependency_closure.py SOURCE_DIR --drop KEY       the same as if KEY were not declared
  check_dependency_closure.py SOURCE_DIR --self-test KEY...
        for each KEY, the check without it must fail and name a usage that KEY provides;
        exit 0 only if every such check failed (shows the check can fail)
Runs under Debian's /usr/bin/python3 (it resolves the modules Debian's interpreter imports).
"""
import ast
import glob
import importlib.util
import os
import pathlib
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

BUILD = {"buildtool_depend", "build_depend", "depend"}
EXPORT = {"build_export_depend", "depend"}
EXEC = {"exec_depend", "depend"}
BUILD_OR_EXEC = BUILD | EXEC | {"build_export_depend"}
ANY = BUILD_OR_EXEC | {"test_depend"}
DEPENDENCY_TAGS = sorted(ANY)
NEED_NAMES = {frozenset(BUILD): "a build dependency", frozenset(EXPORT): "an exported dependency",
              frozenset(EXEC): "a run dependency", frozenset(BUILD_OR_EXEC): "a build or run dependency",
              frozenset(ANY): "a dependency of any type"}

# CMake modules that come with CMake itself or need no package of their own: what they find.
CMAKE_MODULE_PROVIDER = {
    "Threads": None,                      # the C library
    "PkgConfig": ("command", "pkg-config"),
    "Python3": ("file", "/usr/bin/python3"),
}
# Commands resolve as the scripts run them: Debian's own tools first (the scripts put /usr/bin
# first on PATH), never a user's shims.
SYSTEM_PATH = "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin"
SKIP_DIRS = {".git", "build", "build-asan", "build-fuzz", "build-protocol", "install", "results",
             "__pycache__"}
PACKAGE_NAME = "iwander_cbmpc"


class Usage:
    def __init__(self, where, what, need, provider_files=(), ros_package=None, error=None):
        self.where = where                    # file (and line) that uses it
        self.what = what                      # e.g. "imports diagnostic_msgs"
        self.need = frozenset(need)           # dependency tags that satisfy it
        self.provider_files = list(provider_files)
        self.ros_package = ros_package        # a launch file's pkg: the key itself
        self.error = error                    # could not be resolved on this machine
        self.debs = set()                     # Debian packages that provide it


def repository_files(root, suffixes=None, names=None):
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build")]
        for f in filenames:
            if (suffixes and f.endswith(suffixes)) or (names and f in names):
                yield pathlib.Path(dirpath) / f


def need_of(root, path):
    rel = path.relative_to(root).as_posix()
    if rel.startswith(("test/", "fuzz/")) or re.search(r"(test|fuzz)", path.name) or (
            rel.startswith("bench/") and path.suffix in (".sh", ".py", ".test")):
        return ANY
    return None  # the caller's kind decides


# ---- Python ---------------------------------------------------------------------------------
def python_usages(root):
    files = list(repository_files(root, suffixes=(".py",)))
    local = {p.stem for p in files}
    stdlib = set(sys.stdlib_module_names)
    usages = []
    for f in files:
        rel = f.relative_to(root).as_posix()
        need = need_of(root, f) or EXEC
        usages.append(Usage(rel, "runs under /usr/bin/python3", need, [("file", "/usr/bin/python3")]))
        tree = ast.parse(f.read_text(), str(f))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split(".")[0]
                if top in stdlib or top in local:
                    continue
                usages.append(python_module_usage(f"{rel}:{node.lineno}", name, need))
    return usages


def python_module_usage(where, dotted, need):
    parts = dotted.split(".")
    origin = None
    for n in range(len(parts), 0, -1):  # the deepest module that has a file of its own
        try:
            spec = importlib.util.find_spec(".".join(parts[:n]))
        except (ImportError, ValueError):
            spec = None
        if spec is not None and spec.origin and os.path.isfile(spec.origin):
            origin = spec.origin
            break
    if origin is None:
        return Usage(where, f"imports {dotted}", need,
                     error=f"module {dotted} is not installed (install_deps.sh first?)")
    return Usage(where, f"imports {dotted}", need, [("file", origin)])


# ---- CMake ----------------------------------------------------------------------------------
CMAKE_KEYWORDS = {"REQUIRED", "QUIET", "IMPORTED_TARGET", "GLOBAL", "NO_CMAKE_PATH",
                  "NO_CMAKE_ENVIRONMENT_PATH"}
CMAKE_CONFIG_DIRS = ["/usr/lib/cmake", "/usr/lib/x86_64-linux-gnu/cmake", "/usr/share/cmake",
                     "/usr/lib/x86_64-linux-gnu", "/usr/share"]


def cmake_config_file(name):
    wanted = {f"{name}config.cmake".lower(), f"{name}-config.cmake".lower()}
    for base in CMAKE_CONFIG_DIRS:
        for depth in ("*", "*/*", "*/*/*"):
            for f in glob.glob(os.path.join(base, depth)):
                if os.path.basename(f).lower() in wanted and os.path.isfile(f):
                    return f
    return None


def cmake_usages(root):
    usages = []
    files = list(repository_files(root, names={"CMakeLists.txt"})) + \
        list(repository_files(root, suffixes=(".cmake.in",)))
    for f in files:
        rel = f.relative_to(root).as_posix()
        text = re.sub(r"#[^\n]*", "", f.read_text())
        exported = f.name.endswith(".cmake.in")
        need = EXPORT if exported else (need_of(root, f) or BUILD)
        for m in re.finditer(r"\b(find_package|find_dependency)\s*\(\s*([A-Za-z0-9_+-]+)", text):
            name = m.group(2)
            line = text.count("\n", 0, m.start()) + 1
            if name == PACKAGE_NAME:
                continue
            where = f"{rel}:{line}"
            if name in CMAKE_MODULE_PROVIDER:
                provider = CMAKE_MODULE_PROVIDER[name]
                if provider is not None:
                    usages.append(Usage(where, f"find_package({name})", need, [provider]))
                continue
            config = cmake_config_file(name)
            usages.append(Usage(where, f"find_package({name})", need, [("file", config)] if config else [],
                                error=None if config else f"no CMake config file for {name} on this machine"))
        for m in re.finditer(r"(?<![\w/])/usr/bin/([A-Za-z0-9_.+-]+)", text):
            line = text.count("\n", 0, m.start()) + 1
            usages.append(Usage(f"{rel}:{line}", f"runs {m.group(0)}", need, [("file", m.group(0))]))
        for m in re.finditer(r"\b(pkg_check_modules|pkg_search_module)\s*\(([^)]*)\)", text):
            line = text.count("\n", 0, m.start()) + 1
            tokens = m.group(2).split()[1:]
            for token in tokens:
                if token in CMAKE_KEYWORDS or token.startswith("$"):
                    continue
                module = re.split(r"[<>=]", token)[0]
                pcdir = subprocess.run(["pkg-config", "--variable=pcfiledir", module],
                                       capture_output=True, text=True).stdout.strip()
                pc = os.path.join(pcdir, module + ".pc") if pcdir else None
                usages.append(Usage(f"{rel}:{line}", f"pkg-config module {module}", need,
                                    [("file", pc)] if pc and os.path.isfile(pc) else [],
                                    error=None if pc and os.path.isfile(pc) else
                                    f"pkg-config does not know {module} on this machine"))
    return usages


# ---- launch and rostest files ---------------------------------------------------------------
def node_executable(pkg, exe):
    for candidate in (f"/usr/lib/{pkg}/{exe}", f"/usr/libexec/{pkg}/{exe}", f"/usr/share/{pkg}/nodes/{exe}",
                      f"/usr/share/{pkg}/scripts/{exe}", f"/usr/lib/{pkg}/scripts/{exe}"):
        if os.path.isfile(candidate):
            return candidate
    return None


def launch_usages(root):
    usages = []
    for f in list(repository_files(root, suffixes=(".launch", ".test"))):
        rel = f.relative_to(root).as_posix()
        need = need_of(root, f) or EXEC
        text = f.read_text()
        for m in re.finditer(r"\$\(find ([A-Za-z0-9_]+)\)", text):
            pkg = m.group(1)
            if pkg != PACKAGE_NAME:
                usages.append(Usage(rel, f"$(find {pkg})", need, [], ros_package=pkg))
        if f.suffix == ".launch":  # roslaunch starts the rosout node with every launch
            path = node_executable("rosout", "rosout")
            usages.append(Usage(rel, "node rosout/rosout (started by roslaunch)", need,
                                [("file", path)] if path else [], ros_package="rosout",
                                error=None if path else "no executable rosout/rosout on this machine"))
        for element in ET.fromstring(text).iter():
            pkg, exe = element.get("pkg"), element.get("type")
            if element.tag not in ("node", "test") or not pkg or pkg == PACKAGE_NAME:
                continue
            path = node_executable(pkg, exe)
            usages.append(Usage(rel, f"node {pkg}/{exe}", need, [("file", path)] if path else [],
                                ros_package=pkg,
                                error=None if path else f"no executable {pkg}/{exe} on this machine"))
    return usages


# ---- shell scripts --------------------------------------------------------------------------
COMMAND_POSITION = re.compile(
    r"(?:^|[;&|(`]|\$\()\s*"                                   # where a command starts
    r"(?:(?:then|do|else|elif|if|while|until|exec|sudo|\$SUDO|time|!)\s+)*"  # words before it
    r"(?:[A-Za-z_][A-Za-z0-9_]*=[^\s(]*\s+)*"                    # VAR=value prefixes
    r"([A-Za-z][A-Za-z0-9_.+-]*)")
SHELL_WORDS = {"if", "then", "else", "elif", "fi", "for", "while", "until", "do", "done", "case",
               "esac", "in", "function", "select", "local", "export", "return", "set", "shift",
               "source", "trap", "wait", "read", "declare", "readonly", "unset", "eval", "cd",
               "exit", "break", "continue", "mapfile", "let", "shopt", "type", "builtin"}


def readme_commands(path):
    """(line number, line) of the ```bash blocks of a Markdown file: what a reader runs."""
    inside = False
    for n, line in enumerate(path.read_text().splitlines(), 1):
        if line.startswith("```"):
            inside = line.strip() in ("```bash", "```sh", "```shell") and not inside
            continue
        if inside:
            yield n, line


def shell_usages(root):
    usages = []
    files = [f for f in repository_files(root, suffixes=(".sh",))] + [root / ".ci" / "run", root / "README.md"]
    for f in files:
        if not f.is_file():
            continue
        rel = f.relative_to(root).as_posix()
        need = need_of(root, f) or BUILD_OR_EXEC
        seen = set()
        lines = readme_commands(f) if f.suffix == ".md" else enumerate(f.read_text().splitlines(), 1)
        for n, line in lines:
            code = re.sub(r"(^|\s)#.*", "", line)
            code = re.sub(r"'[^']*'", "''", code)        # quoted text is not a command
            if re.search(r"-G\s*\"?Ninja", code) and "ninja" not in seen:
                seen.add("ninja")
                usages.append(Usage(f"{rel}:{n}", "builds with Ninja", need, [("command", "ninja")]))
            for m in re.finditer(r"CMAKE_(?:C|CXX)_COMPILER=([A-Za-z0-9_.+-]+)", code):
                usages.append(Usage(f"{rel}:{n}", f"compiles with {m.group(1)}", need,
                                    [("command", m.group(1))]))
            for m in re.finditer(r"(?<![\w/$])/(?:usr|etc)/[A-Za-z0-9_./+-]+", code):
                if os.path.isfile(m.group(0)) and m.group(0) not in seen:
                    seen.add(m.group(0))
                    usages.append(Usage(f"{rel}:{n}", f"uses {m.group(0)}", need, [("file", m.group(0))]))
            for m in COMMAND_POSITION.finditer(code):
                word = m.group(1)
                if word in SHELL_WORDS or word in seen or "=" in word:
                    continue
                path = shutil.which(word, path=SYSTEM_PATH)
                if path is None:
                    continue  # a function of the script, a builtin or a variable's value
                seen.add(word)
                usages.append(Usage(f"{rel}:{n}", f"runs {word}", need, [("command", word)]))
    return usages


# ---- resolution -----------------------------------------------------------------------------
def dpkg_owners(paths):
    """Debian packages that own each path (symlinks followed), by one dpkg -S call."""
    owners = {}
    # dpkg lists a file by the path its package ships: /bin/x for what /usr/bin/x shows on a
    # merged-/usr system, and the symlink rather than its target (or the other way round).
    aliases = {}
    for p in paths:
        names = {p, os.path.realpath(p)}
        names |= {n[len("/usr"):] for n in names if n.startswith(("/usr/bin/", "/usr/sbin/", "/usr/lib/"))}
        aliases[p] = names
    queries = sorted(set().union(*aliases.values())) if aliases else []
    if not queries:
        return owners
    out = subprocess.run(["dpkg", "-S"] + queries, capture_output=True, text=True).stdout
    by_path = {}
    for line in out.splitlines():
        if ": " not in line or line.startswith("diversion"):
            continue
        pkgs, path = line.split(": ", 1)
        by_path.setdefault(path, set()).update(p.strip().split(":")[0] for p in pkgs.split(","))
    for p, names in aliases.items():
        owners[p] = set().union(*(by_path.get(n, set()) for n in names))
    return owners


def base_system_packages(debs):
    """Of debs, those the base system always has (priority required or important)."""
    if not debs:
        return set()
    out = subprocess.run(["dpkg-query", "-W", "-f", "${Package} ${Priority}\n"] + sorted(debs),
                         capture_output=True, text=True).stdout
    return {line.split()[0] for line in out.splitlines()
            if len(line.split()) == 2 and line.split()[1] in ("required", "important")}


def resolve(usages):
    paths = {}
    for u in usages:
        for kind, value in u.provider_files:
            path = shutil.which(value, path=SYSTEM_PATH) if kind == "command" else value
            if path:
                paths.setdefault(path, []).append(u)
            else:
                u.error = f"{value} is not on this machine"
    owners = dpkg_owners(list(paths))
    for path, users in paths.items():
        for u in users:
            u.debs |= owners.get(path, set())
            if not owners.get(path):
                u.error = f"{path} belongs to no Debian package"
    base = base_system_packages({d for u in usages for d in u.debs})
    return [u for u in usages if not (u.debs and u.debs <= base and u.ros_package is None)]


# ---- declarations ---------------------------------------------------------------------------
def declarations(root):
    """[(tag, key)] of package.xml, and {key: [Debian packages]} of rosdep/debian.yaml, as read
    by scripts/install_deps.sh itself (its parser is the one that installs)."""
    manifest = ET.parse(root / "package.xml").getroot()
    declared = [(e.tag, e.text.strip()) for e in manifest if e.tag in DEPENDENCY_TAGS]
    out = subprocess.run([str(root / "scripts" / "install_deps.sh"), "--print"], capture_output=True,
                         text=True)
    problems = []
    if out.returncode != 0:
        problems.append(f"install_deps.sh --print failed: {out.stderr.strip()}")
    printed = [line.split() for line in out.stdout.splitlines() if line.strip()]
    mapping = {fields[1]: fields[2:] for fields in printed}
    if sorted((f[0], f[1]) for f in printed) != sorted(declared):
        problems.append("install_deps.sh reads other declarations than package.xml holds: "
                        f"{sorted(set(declared) ^ {(f[0], f[1]) for f in printed})}")
    return declared, mapping, problems


def rosdep_map(root):
    """{key: [Debian packages]} of every key of rosdep/debian.yaml, declared or not: the keys a
    gap's message can suggest."""
    keys, key = {}, None
    for line in (root / "rosdep" / "debian.yaml").read_text().splitlines():
        m = re.match(r"^([A-Za-z0-9_.+-]+):\s*$", line)
        if m:
            key = m.group(1)
            continue
        m = re.match(r"^\s+debian:\s*\[([^\]]*)\]", line)
        if m and key:
            keys[key] = [p.strip() for p in m.group(1).split(",") if p.strip()]
    return keys


def check(usages, declared, mapping, dropped=(), known=None):
    declared = [(tag, key) for tag, key in declared if key not in dropped]
    errors = []
    for u in usages:
        if u.error:
            errors.append(f"{u.where}: {u.what}: {u.error}")
            continue
        ok_tags = {tag for tag, key in declared
                   if (u.ros_package is None or key == u.ros_package)
                   and (u.ros_package is not None and not u.debs or set(mapping.get(key, [])) & u.debs)}
        if not ok_tags & u.need:
            candidates = sorted(k for k, debs in (known or mapping).items() if set(debs) & u.debs) or \
                ([u.ros_package] if u.ros_package else [])
            has = sorted({f"<{t}>{k}" for t, k in declared if k in candidates})
            errors.append(f"{u.where}: {u.what} (Debian {', '.join(sorted(u.debs)) or '?'}) needs "
                          f"{NEED_NAMES[u.need]} of package.xml providing it"
                          + (f"; declared only as {', '.join(has)}" if has else "")
                          + (f"; the key is {' or '.join(candidates)}" if candidates else
                             "; no key of rosdep/debian.yaml lists that Debian package"))
    return errors


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    root = pathlib.Path(argv[1]).resolve()
    args = argv[2:]
    declared, mapping, problems = declarations(root)
    known = {**rosdep_map(root), **mapping}
    usages = resolve(python_usages(root) + cmake_usages(root) + launch_usages(root) + shell_usages(root))
    if args[:1] == ["--self-test"] and len(args) > 1:
        failed = 0
        for key in args[1:]:
            errors = [e for e in check(usages, declared, mapping, dropped=(key,), known=known)
                      if e not in check(usages, declared, mapping, known=known)]
            print(f"without {key}: {len(errors)} gaps found" + "".join(f"\n  {e}" for e in errors[:3]))
            if not errors:
                print(f"SELF-TEST FAILED: removing {key} from package.xml went unnoticed")
                failed = 1
        return failed
    dropped = ()
    if args[:1] == ["--drop"] and len(args) == 2:
        dropped = (args[1],)
    elif args:
        print(f"unknown arguments {args}\n{__doc__}", file=sys.stderr)
        return 2
    errors = problems + check(usages, declared, mapping, dropped, known)
    unused = sorted({k for _, k in declared} - {k for k, debs in mapping.items()
                                                for u in usages if set(debs) & u.debs or u.ros_package == k})
    print(f"check_dependency_closure: {len(usages)} usages, {len(declared)} declarations"
          + (f" ({len(dropped)} dropped)" if dropped else ""))
    if unused:
        print("declared, used by nothing this check sees (used otherwise, see package.xml): "
              + ", ".join(unused))
    if errors:
        print("dependency gaps:\n  " + "\n  ".join(errors))
        return 1
    print("every usage resolves to a declared dependency of the right type")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
