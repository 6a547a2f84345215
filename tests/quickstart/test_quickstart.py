"""The README's quick start, run verbatim as a new user would paste it.

The fenced blocks of README.md's "Quick start" section are extracted as they
are written: a block marked `<!-- quickstart -->` on the line before its fence
is run, one marked `<!-- quickstart: root -->` (installing the Debian packages)
is only checked, since the machine running the test has them already. Every
fenced block of the section must carry one of the two marks, so a block added
to the quick start is tested or declared root-only.

The run blocks are joined in order into one script and run once by `sh` (dash)
and once by `bash`, each:
- as a user that is not root (the current user, or when the test runs as root
  a system user it creates with useradd),
- in a fresh copy of the source tree (the files git knows of, as a clone has),
- with a fresh, empty HOME and a minimal environment (PATH=/usr/bin:/bin), so
  the service's data directory under $HOME is fresh too,
- on 127.0.0.1:8080, the README's port: when that port is taken the test is
  skipped, saying so, since the README's commands cannot be run as written.

The README's own wait for /healthz is bounded; the test bounds each whole run
(PHOTONMAP_QUICKSTART_TIMEOUT seconds, default 2700: the first run compiles
the library, CLI and service) and every wait of its own. A compiler cache
shared by the two runs (and kept between test runs when CTest passes
PHOTONMAP_QUICKSTART_CCACHE_DIR) keeps the second build short; it changes no
command of the README. The pip install of the Python client needs PyPI: when
PyPI cannot be reached the test is skipped, saying so.
"""

from __future__ import annotations

import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
PORT = 8080
USER = "pmquickstart"  # created with useradd when the test runs as root
RUN_TIMEOUT = float(os.environ.get("PHOTONMAP_QUICKSTART_TIMEOUT", "2700"))

MARK = re.compile(r"^<!--\s*quickstart(?::\s*(root))?\s*-->\s*$")
FENCE = re.compile(r"^```")


# -- the README's blocks ------------------------------------------------------------------

def quickstart_blocks(text: str) -> list[tuple[str, str]]:
    """[(kind, code)] of the "## Quick start" section, kind "run" or "root"."""
    lines = text.splitlines()
    start = next((i for i, l in enumerate(lines) if re.match(r"^## Quick start\b", l)), None)
    assert start is not None, "README.md has no '## Quick start' section"
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    blocks, i = [], start + 1
    while i < end:
        if FENCE.match(lines[i]):
            mark = MARK.match(lines[i - 1])
            assert mark, (f"README.md line {i + 1}: a fenced block of the quick start without "
                          "<!-- quickstart --> or <!-- quickstart: root --> on the line before it")
            assert lines[i].strip() in ("```sh", "```bash", "```shell"), \
                f"README.md line {i + 1}: quick-start blocks are shell blocks (```sh)"
            j = next(k for k in range(i + 1, end) if FENCE.match(lines[k]))
            blocks.append(("root" if mark.group(1) else "run", "\n".join(lines[i + 1:j]) + "\n"))
            i = j + 1
        else:
            i += 1
    return blocks


def run_blocks() -> list[str]:
    return [code for kind, code in quickstart_blocks(README.read_text()) if kind == "run"]


def test_quickstart_blocks_are_marked_and_the_root_block_names_real_scripts():
    blocks = quickstart_blocks(README.read_text())
    kinds = [k for k, _ in blocks]
    assert "run" in kinds and kinds.count("root") == 1, kinds
    root = next(code for k, code in blocks if k == "root")
    for line in filter(None, (l.strip() for l in root.splitlines())):
        # The command a user runs: sudo and a script of this repository.
        assert line.startswith("sudo ./scripts/"), line
        script = REPO / line.split()[1]
        assert script.is_file() and os.access(script, os.X_OK), script
    joined = "".join(code for k, code in blocks if k == "run")
    # What makes the blocks work pasted into sh as well as bash.
    assert "kill %" not in joined, "job specs (kill %1) do not work in sh: kill a saved $!"
    assert "/healthz" in joined, "the first request must wait for /healthz"
    assert "pip install clients/python" not in joined
    for line in joined.splitlines():
        if re.search(r"\bcurl\b", line) and "python3 -c" not in line.split("curl")[0]:
            assert "-fsS" in line, f"curl without -fsS: {line}"


# -- the environment ----------------------------------------------------------------------

def port_is_free(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def pypi_reachable(tmp: Path) -> bool:
    """One download of setuptools (what pip's isolated build of the client needs)."""
    try:
        r = subprocess.run(["/usr/bin/python3", "-m", "pip", "download", "--quiet", "--no-deps",
                            "--dest", str(tmp), "setuptools>=61"],
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    except subprocess.TimeoutExpired:
        return False
    return r.returncode == 0


def quickstart_user() -> tuple[int, int, str]:
    """(uid, gid, name) of a user that is not root."""
    if os.geteuid() != 0:
        pw = pwd.getpwuid(os.geteuid())
        return pw.pw_uid, pw.pw_gid, pw.pw_name
    try:
        pw = pwd.getpwnam(USER)
    except KeyError:
        useradd = shutil.which("useradd") or "/usr/sbin/useradd"
        subprocess.run([useradd, "--system", "--user-group", "--no-create-home",
                        "--home-dir", "/nonexistent", "--shell", "/bin/sh", USER],
                       check=True, timeout=60)
        pw = pwd.getpwnam(USER)
    return pw.pw_uid, pw.pw_gid, pw.pw_name


def copy_sources(dst: Path) -> None:
    """The files of a clone: tracked and untracked-but-not-ignored ones."""
    files = None
    if shutil.which("git"):
        r = subprocess.run(["git", "-C", str(REPO), "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                           capture_output=True, timeout=60)
        if r.returncode == 0:
            files = [f for f in r.stdout.decode().split("\0") if f]
    if files is None:
        skip = re.compile(r"^(build[^/]*|install[^/]*|out|\.git)(/|$)")
        files = [str(p.relative_to(REPO)) for p in REPO.rglob("*")
                 if p.is_file() and not skip.match(str(p.relative_to(REPO)))]
    for f in files:
        src = REPO / f
        if not src.is_file():  # deleted in the work tree, not yet in the index
            continue
        (dst / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dst / f)


def chown_tree(root: Path, uid: int, gid: int) -> None:
    if os.geteuid() != 0:
        return  # the current user's own files already
    os.chown(root, uid, gid)
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            os.chown(os.path.join(dirpath, name), uid, gid, follow_symlinks=False)


def reachable_by(path: Path, uid: int) -> bool:
    """Every parent of path can be traversed by uid (others' x bit, or owned)."""
    for p in [path, *path.parents]:
        st = p.stat()
        if st.st_uid != uid and not st.st_mode & 0o001:
            return False
    return True


def kill_group(pgid: int) -> None:
    """Ends what the quick start left running: only the session the test started."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        if not group_alive(pgid):
            return
        try:
            os.killpg(pgid, sig)
        except ProcessLookupError:
            return
        for _ in range(50):
            if not group_alive(pgid):
                return
            time.sleep(0.1)


def group_alive(pgid: int) -> bool:
    """A process of the group that is not a zombie (PID 1 may not reap them)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
        except OSError:
            continue
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False


# -- the run ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def scratch():
    """A directory the quick-start user owns, and the compiler cache both runs share."""
    top = Path(tempfile.mkdtemp(prefix="photonmap-quickstart-"))
    try:
        yield top
    finally:
        shutil.rmtree(top, ignore_errors=True)


@pytest.fixture(scope="module")
def preconditions(scratch):
    if not port_is_free(PORT):
        pytest.skip(f"127.0.0.1:{PORT} is in use: the README's quick start serves on that port, "
                    f"so it cannot be run as written while another program holds it")
    for tool in ("sh", "bash", "cmake", "ninja", "curl"):
        if not shutil.which(tool):
            pytest.skip(f"{tool} is not installed (scripts/install-deps.sh installs it)")
    if not pypi_reachable(scratch / "pypi-probe"):
        pytest.skip("PyPI cannot be reached: the quick start pip-installs the Python client into a venv")
    uid, gid, name = quickstart_user()
    ccache = os.environ.get("PHOTONMAP_QUICKSTART_CCACHE_DIR")
    ccache_dir = Path(ccache) if ccache else scratch / "ccache"
    ccache_dir.mkdir(parents=True, exist_ok=True)
    if os.geteuid() == 0 and reachable_by(ccache_dir, uid):
        chown_tree(ccache_dir, uid, gid)
    elif not os.access(ccache_dir, os.W_OK | os.X_OK):
        ccache_dir = scratch / "ccache"
        ccache_dir.mkdir(exist_ok=True)
    chown_tree(scratch, uid, gid)
    return uid, gid, name, ccache_dir


@pytest.mark.parametrize("shell", ["sh", "bash"])
def test_quickstart_runs_verbatim(shell, scratch, preconditions):
    uid, gid, name, ccache_dir = preconditions
    if not port_is_free(PORT):
        pytest.skip(f"127.0.0.1:{PORT} is in use (by another program, or a photonmapd the previous run left)")
    work = scratch / shell
    src, home = work / "photonmap", work / "home"
    src.mkdir(parents=True)
    home.mkdir()
    copy_sources(src)
    blocks = run_blocks()
    # The blocks as they are, one after the other in one shell (as pasted into
    # one terminal); the echo lines between them are the test's, so that a
    # failure names its block.
    script = "".join(f"echo '--- quickstart block {i + 1} of {len(blocks)}' >&2\n{code}"
                     for i, code in enumerate(blocks))
    (work / "quickstart.sh").write_text(script)
    chown_tree(work, uid, gid)

    env = {
        "HOME": str(home), "USER": name, "LOGNAME": name, "SHELL": shutil.which(shell),
        "PATH": "/usr/local/bin:/usr/bin:/bin",  # Debian's default PATH for a user
        "LANG": "C.UTF-8", "TERM": "dumb",
        # A compiler cache for the build block (README: ccache is used when
        # installed); relative paths under base_dir make the two copies' builds share it.
        "CCACHE_DIR": str(ccache_dir), "CCACHE_BASEDIR": str(scratch),
    }
    # Switching user needs root; otherwise the current user runs it as is.
    as_user = {"user": uid, "group": gid, "extra_groups": []} if os.geteuid() == 0 else {}
    log_path = work / "quickstart.log"
    with open(log_path, "wb") as log:
        proc = subprocess.Popen([shutil.which(shell), "-e", "-x", str(work / "quickstart.sh")],
                                cwd=src, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=log, start_new_session=True, **as_user)
        try:
            out, _ = proc.communicate(timeout=RUN_TIMEOUT)
        except subprocess.TimeoutExpired:
            kill_group(proc.pid)
            proc.communicate(timeout=30)
            pytest.fail(f"the quick start in {shell} took longer than {RUN_TIMEOUT:.0f} s; "
                        f"log:\n{tail(log_path)}")
    stdout = out.decode(errors="replace")
    print(f"--- {shell}: stdout of the quick start\n{stdout}")
    try:
        assert proc.returncode == 0, (f"the quick start failed in {shell} (exit {proc.returncode})\n"
                                      f"stdout:\n{stdout[-3000:]}\nlog:\n{tail(log_path)}")
        # The server was stopped by the README's own last block (SIGTERM, clean exit).
        deadline = time.monotonic() + 30
        while group_alive(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not group_alive(proc.pid), "photonmapd still runs after the quick start's kill"
        log_text = log_path.read_text(errors="replace")
        assert "photonmapd: stopped" in log_text, f"photonmapd did not stop cleanly:\n{tail(log_path)}"
    finally:
        kill_group(proc.pid)

    png = b"\x89PNG\r\n\x1a\n"
    assert (src / "out" / "cornell.exr").read_bytes()[:4] == b"\x76\x2f\x31\x01", "CLI EXR"
    assert (src / "out" / "cornell.png").read_bytes()[:8] == png, "CLI PNG"
    assert (src / "out" / "frame.png").read_bytes()[:8] == png, "service frame"
    # The README's own photonmapd answered (not another server on the port).
    assert f"listening on http://127.0.0.1:{PORT}" in stdout, stdout
    assert re.search(r"^cornell ready$", stdout, re.M), stdout
    assert re.search(r"^\(256, 256, 3\) float32 0\.\d+", stdout, re.M), stdout
    assert (home / ".local" / "bin" / "photonmapd").is_file()
    assert (home / ".local" / "share" / "photonmapd").is_dir()


def tail(path: Path, n: int = 60) -> str:
    return "\n".join(path.read_text(errors="replace").splitlines()[-n:])
