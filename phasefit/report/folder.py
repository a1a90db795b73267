"""The report folder as phasefit's own: staged, locked, replaced only when it is phasefit's.

A report is written into a temporary sibling folder (``.<name>.tmp-<random>`` beside ``--out``)
and renamed into place only when every file is written (on Linux one atomic exchange with
the previous report), so a reader never sees a partial report, and an interrupted or failed
run leaves the previous report exactly as it was. The last file written is :data:`MANIFEST`,
the list of the files phasefit wrote (with sizes) and the run's metadata (date, command
options); it marks the folder as phasefit's. ``force`` replaces a folder only if it holds a
manifest and nothing but the files listed in it, and never ``.`` (or any folder holding the
working directory), the home folder, the root, or a symlink. An exclusive lock
(:mod:`filelock`, the file ``.<name>.lock`` beside the folder) keeps two runs off one
folder; the lock file is left in place on purpose (deleting a lock file while another
process waits on it is what makes lock files unsafe), except when the failed run created
its folder's parent itself.

Every check that can fail runs in :meth:`ReportFolder.check`, before any sampling.
"""

import datetime
import errno
import hashlib
import json
import os
import pickle
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path


from .._version import __version__
from ..atomic import commit_stage, stage_beside
from ..errors import PhasefitError
from ..families import get_family
from ..processes import chunks

__all__ = ["ReportFolder", "OutputFile", "MANIFEST", "file_stems", "MAX_STEM", "SpilledList",
           "SampleWriter", "write_sample_files", "write_summary", "write_report",
           "check_output_folder"]

#: Name of the manifest that marks a folder as a phasefit report.
MANIFEST = "phasefit-manifest.json"
#: Longest file-name stem made from a sample name (characters, all ASCII): leaves room for
#: ``_<family>_<plot>.png`` well inside the usual 255-byte limit of a file name.
MAX_STEM = 80
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def file_stems(names):
    """Unique, safe file-name stems for sample names (a mapping name -> stem).

    A name made only of ASCII letters, digits, ``.``, ``_`` and ``-`` (not starting with a
    dot) is used as it is; any other name is sanitised, shortened to :data:`MAX_STEM`
    characters and given a suffix from its own SHA-256 (``s/1`` -> ``s_1-b6a3c3d6``), so the
    suffix depends on the name alone. If two stems still meet (also compared
    case-insensitively, for case-insensitive file systems), both get the suffix, lengthened
    until they differ: ``S1`` alone is ``S1``, beside ``s1`` it is ``S1-3696ad59``. The stems
    are therefore the same in every run on the same set of names.
    """
    def digest(name):
        return hashlib.sha256(name.encode("utf-8", "surrogatepass")).hexdigest()

    def stem(name, n_hex):
        base = _UNSAFE.sub("_", name).lstrip(".") or "_"
        if n_hex == 0:
            return base
        return f"{base[:MAX_STEM - n_hex - 1]}-{digest(name)[:n_hex]}"

    names = list(names)
    n_hex = {}
    for name in names:
        plain = _UNSAFE.sub("_", name) == name and not name.startswith(".") and \
            len(name) <= MAX_STEM
        n_hex[name] = 0 if plain else 8
    while True:
        stems = {name: stem(name, n_hex[name]) for name in names}
        seen = {}
        for name in names:
            seen.setdefault(stems[name].casefold(), []).append(name)
        clashes = [group for group in seen.values() if len(group) > 1]
        if not clashes:
            return stems
        for group in clashes:
            for name in group:
                n_hex[name] = min(64, max(8, 2 * n_hex[name]))
        if all(n_hex[name] == 64 for group in clashes for name in group):
            raise PhasefitError(f"cannot make distinct file names for samples "
                                f"{clashes[0]!r}")  # a SHA-256 collision: never in practice


def _refused_place(out):
    """Why ``out`` can never be a report folder, or None."""
    resolved = out.resolve()
    cwd = Path.cwd().resolve()
    if resolved == cwd or resolved in cwd.parents:
        return ("it is the current folder or holds it; a report goes into a folder of its "
                "own (e.g. --out reports/run1)")
    try:
        home = Path.home().resolve()
    except (RuntimeError, KeyError):         # no home folder known
        home = None
    if resolved == home:
        return "it is your home folder; a report goes into a folder of its own"
    if resolved == Path(resolved.anchor):
        return "it is the root of the file system"
    return None


class _Staged:
    """What a report folder and a single output file share: the checks of the place, the
    lock beside it, staging, commit on success and abort (the previous output untouched) on
    any error or interrupt. Subclasses make the stage and commit it."""

    #: What the output is called in messages.
    what = "output"

    def __init__(self, out, force=False, option="--out"):
        if str(out) == "":
            raise PhasefitError(f"{option}: expected a name, got an empty string")
        self.out = Path(out)
        self.force = force
        self.option = option
        self.stage = None
        self._lock = None
        self._created = []

    def _check_place(self):
        """The checks both kinds share: no symlink, writable parent, a short enough name."""
        out = self.out
        if out.is_symlink():
            raise PhasefitError(f"{self.what} {out} is a symbolic link (to "
                                f"{os.readlink(out)}); phasefit writes only a real "
                                f"{'folder' if self.is_folder else 'file'} of its own, never "
                                f"through a link: choose another {self.option}")
        parent = self.parent
        if parent.exists() and not parent.is_dir():
            raise PhasefitError(f"cannot create {self.what} {out}: {parent} is not a folder")
        existing = parent
        while not existing.exists():
            if existing.is_symlink():
                raise PhasefitError(f"cannot create {self.what} {out}: {existing} is a "
                                    f"dangling symbolic link")
            existing = existing.parent
        if not existing.is_dir():
            raise PhasefitError(f"cannot create {self.what} {out}: {existing} is not a "
                                f"folder")
        if not os.access(existing, os.W_OK | os.X_OK):
            raise PhasefitError(f"cannot create {self.what} {out}: {existing} is not "
                                f"writable")
        if len(out.name.encode("utf-8", "surrogatepass")) > 200:
            raise PhasefitError(f"{self.what} name {out.name[:40]!r}... is too long "
                                f"(at most 200 bytes)")

    @property
    def parent(self):
        return self.out.absolute().parent

    @property
    def lock_path(self):
        return self.parent / f".{self.out.name}.lock"

    def staging(self, run_info=None):
        """Context manager: lock, stage, and commit on success (abort on any exception)."""
        return _Staging(self, run_info or {})

    def _begin(self):
        from filelock import FileLock, Timeout

        missing = [p for p in [self.parent, *self.parent.parents] if not p.exists()]
        self.parent.mkdir(parents=True, exist_ok=True)
        self._created = missing            # removed again if the run fails
        lock = FileLock(str(self.lock_path), timeout=0)
        try:
            lock.acquire()
        except Timeout:
            raise PhasefitError(f"another phasefit run is writing {self.out} (lock "
                                f"{self.lock_path}); wait for it to finish or choose another "
                                f"{self.option}") from None
        self._lock = lock
        try:
            self.check()         # again, now under the lock: the place may have changed
            self._make_stage()
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o777 if self.is_folder else 0o666
            os.chmod(self.stage, mode & ~umask)     # mkdtemp's/mkstemp's 0700/0600 is not ours
        except BaseException:
            self._release()
            raise

    def _remove_created(self):
        # A failed run into a new folder tree leaves no empty folders (nor their lock file:
        # no other run can have been waiting on a lock in a folder this run created).
        if self._created:
            self.lock_path.unlink(missing_ok=True)
            for folder in self._created:
                try:
                    folder.rmdir()
                except OSError:
                    break

    def _release(self):
        if self._lock is not None:
            self._lock.release()
            self._lock = None


class ReportFolder(_Staged):
    """A report folder being written: check, then stage, then commit (or abort).

    Parameters
    ----------
    out : str or Path
        The report folder.
    force : bool
        Replace an existing report folder (only one that phasefit wrote).
    option : str
        The command-line option that named the folder, for messages.
    what : str
        What the folder is called in messages (default "report folder"; e.g. "figures
        folder" for ``phasefit figures --out``).

    Use :meth:`check` before any expensive work; then ``with folder.staging(): ...`` writes
    into :attr:`stage` (paths from :meth:`path`) and renames it into place on success, or
    removes it (leaving any previous report untouched) on any error or interrupt.
    """

    what = "report folder"
    is_folder = True

    def __init__(self, out, force=False, option="--out", what=None):
        super().__init__(out, force, option)
        if what is not None:
            self.what = what
        self._files = []

    # -- checks -------------------------------------------------------------------------
    def check(self):
        """Every check that can fail, before any work: raises PhasefitError saying why."""
        out = self.out
        self._check_place()
        why = _refused_place(out)
        if why:
            raise PhasefitError(f"refusing to use {out} as the {self.what}: {why}")
        if out.exists() or os.path.lexists(out):
            if not out.is_dir():
                raise PhasefitError(f"{out} exists and is not a folder")
            if any(out.iterdir()):
                if not self.force:
                    raise PhasefitError(f"{self.what} {out} already exists and is not "
                                        f"empty; pass --force to replace it or {self.option} "
                                        f"to choose another")
                self._check_replaceable()
        return self

    def _check_replaceable(self):
        out = self.out
        manifest = out / MANIFEST
        if manifest.is_symlink() or not manifest.is_file():
            raise PhasefitError(f"refusing to replace {out}: it has no {MANIFEST}, so it is "
                                f"not a {self.what} phasefit wrote (it may hold your own "
                                f"files); choose another {self.option}")
        try:
            listed = set(json.loads(manifest.read_text(encoding="utf-8"))["files"])
        except (OSError, ValueError, KeyError, TypeError):
            raise PhasefitError(f"refusing to replace {out}: its {MANIFEST} is unreadable, "
                                f"so phasefit cannot tell its files from yours") from None
        foreign = []
        for root, dirs, files in os.walk(out):
            for name in dirs + files:
                full = Path(root) / name
                rel = full.relative_to(out).as_posix()
                if full.is_symlink():
                    foreign.append(f"{rel} (a symbolic link)")
                elif name in files and rel != MANIFEST and rel not in listed:
                    foreign.append(rel)
        if foreign:
            more = f" and {len(foreign) - 3} more" if len(foreign) > 3 else ""
            raise PhasefitError(f"refusing to replace {out}: it holds files phasefit did not "
                                f"write ({', '.join(foreign[:3])}{more}); move them or "
                                f"choose another {self.option}")

    # -- writing ------------------------------------------------------------------------
    def path(self, relative):
        """Path of a new file inside the staged folder (its folder created), recorded in the
        manifest."""
        full = self.stage / relative
        full.parent.mkdir(parents=True, exist_ok=True)
        self._files.append(Path(relative).as_posix())
        return full

    def record(self, relatives):
        """Add files already written into the staged folder (e.g. by a worker process) to
        the manifest."""
        self._files.extend(Path(r).as_posix() for r in relatives)

    def write_text(self, relative, text):
        full = self.path(relative)
        full.write_text(text, encoding="utf-8")
        return full

    def files(self):
        """Relative paths written so far (in order)."""
        return list(self._files)

    def _make_stage(self):
        self.stage = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.tmp-", dir=self.parent))

    def _commit(self, run_info):
        # Sorted: the manifest must not depend on the order in which --jobs finished them.
        files = {rel: (self.stage / rel).stat().st_size for rel in sorted(self._files)}
        meta = {"phasefit_version": __version__, "files": files,
                "date": datetime.datetime.now(datetime.timezone.utc).isoformat(
                    timespec="seconds"), **run_info}
        (self.stage / MANIFEST).write_text(json.dumps(meta, indent=2) + "\n",
                                           encoding="utf-8")
        if not os.path.lexists(self.out):
            os.rename(self.stage, self.out)
            self.stage = None
            return
        if _exchange(self.stage, self.out):
            # One atomic swap: a reader sees the old report or the new one, never neither.
            old, self.stage = self.stage, None
            shutil.rmtree(old, ignore_errors=True)
            return
        # Elsewhere two renames (the old folder aside, the new one in), undone if the second
        # fails or is interrupted; the old report is deleted only after.
        aside = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.old-", dir=self.parent))
        os.rename(self.out, aside / "report")
        try:
            os.rename(self.stage, self.out)
        except BaseException:
            os.rename(aside / "report", self.out)
            aside.rmdir()
            raise
        self.stage = None
        shutil.rmtree(aside, ignore_errors=True)

    def _abort(self):
        if self.stage is not None:
            shutil.rmtree(self.stage, ignore_errors=True)
            self.stage = None


class OutputFile(_Staged):
    """One output file (a mesh, a picture, ``--to-assess`` rows) written as a report is:
    checked before any work, staged beside its place (``.<name>.tmp-<random><suffix>``),
    fsynced and renamed over it only when complete (one atomic ``rename``), under the lock
    ``.<name>.lock``; an error or interrupt removes the stage and leaves a previous file as
    it was. Never written through a symbolic link (dangling or not), never over a folder;
    an existing file is replaced only with ``force``.

    ``with OutputFile(out, force).check().staging() as f: write(f.stage)``.
    """

    what = "output file"
    is_folder = False

    def check(self):
        out = self.out
        self._check_place()
        if out.is_dir():
            raise PhasefitError(f"{out} is a folder; {self.option} names a file")
        if not self.parent.is_dir():
            raise PhasefitError(f"cannot write {out}: folder {self.parent} does not exist")
        if os.path.lexists(out):
            if not out.is_file():
                raise PhasefitError(f"{out} exists and is not a regular file")
            if not self.force:
                raise PhasefitError(f"{out} already exists; pass --force to overwrite")
        return self

    def _make_stage(self):
        self.stage = stage_beside(self.out)

    def _commit(self, run_info):
        commit_stage(self.stage, self.out)    # fsync, then one atomic rename over the file
        self.stage = None

    def _abort(self):
        if self.stage is not None:
            self.stage.unlink(missing_ok=True)
            self.stage = None


def _exchange(a, b):
    """Swap two paths atomically (Linux ``renameat2(RENAME_EXCHANGE)``); False where the
    system has no such call."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False            # the kernel or the file system cannot exchange: two renames
    raise OSError(err, os.strerror(err), str(b))


class _Staging:
    def __init__(self, folder, run_info):
        self.folder, self.run_info = folder, run_info

    def __enter__(self):
        self.folder._begin()
        return self.folder

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                try:
                    self.folder._commit(self.run_info)
                except BaseException:
                    self.folder._abort()
                    raise
            else:
                self.folder._abort()
        except BaseException:
            self.folder._release()
            self.folder._remove_created()
            raise
        else:
            self.folder._release()
            if exc_type is not None:
                self.folder._remove_created()
        return False


# -- the files of a report ------------------------------------------------------------------
def _posterior_attrs(assessment, result, run_seed):
    """The attributes of a run's ArviZ file: what it is, and how to reproduce it."""
    fam = get_family(result.family)
    d = result.diagnostics
    attrs = {"family": fam.key, "family_name": fam.name, "sample": assessment.sample.sample,
             "labyrinths": f"first {fam.labyrinths[0]}, second {fam.labyrinths[1]}",
             "seed": int(d["seed"]), "burn_in": int(d["burn_in"]),
             "omega0_prior": result.omega0_prior,
             "seed_description": "seed of this family's run (assess_family(..., seed=seed) "
                                 "repeats it); the report's --seed is run_seed"}
    if run_seed is not None:
        attrs["run_seed"] = int(run_seed)
    return attrs


def _write_sample(stage, assessment, stem, plots, arviz=False, run_seed=None):
    """Write one sample's chains (and figures) into the folder ``stage``; the relative paths.
    Usable in any process on this machine (it touches nothing but its own files).

    ``arviz``: also ``chains/<stem>_<family>.nc``, the ArviZ InferenceData file of each
    run (:func:`.chains.write_inference_data`); ``run_seed`` is the report's seed, recorded
    in it."""
    from .chains import write_chain_csv, write_inference_data
    from .summary import _write_plots

    def path(relative):
        full = Path(stage) / relative
        full.parent.mkdir(parents=True, exist_ok=True)
        return full

    written = []
    for r in assessment.results:
        rel = f"chains/{stem}_{r.family}.csv"
        write_chain_csv(path(rel), r.chain)
        written.append(rel)
        if arviz:
            rel = f"chains/{stem}_{r.family}.nc"
            write_inference_data(path(rel), r.chain, r.log_prob,
                                 _posterior_attrs(assessment, r, run_seed))
            written.append(rel)
    if plots:
        import matplotlib

        matplotlib.use("Agg")
        paths = _write_plots([assessment], lambda name: path(f"plots/{name}"),
                             {assessment.sample.sample: stem})
        written += [p.relative_to(stage).as_posix() for p in paths]
    return written


def write_sample_files(folder, assessment, stem, plots=True, arviz=False, run_seed=None):
    """Write one sample's chains (and figures) into the staged ``folder``, as soon as the
    sample is done; returns the relative paths written. ``arviz``: also the ArviZ
    InferenceData file of each run, ``chains/<stem>_<family>.nc`` (needs the
    ``phasefit[arviz]`` extra; ``run_seed``, the report's seed, is recorded in it)."""
    written = _write_sample(folder.stage, assessment, stem, plots, arviz, run_seed)
    folder.record(written)
    return written


@dataclass(frozen=True)
class SampleWriter:
    """Writes a finished sample's files into a staged folder, then drops its chains, draws
    and grids (on disk now): returns ``(light assessment, relative paths)``.

    Picklable, so that worker processes on this machine write their own samples (the
    writing then scales with ``--jobs`` too); the caller records the paths in the manifest
    (:meth:`ReportFolder.record`).
    """

    stage: str
    stems: dict
    plots: bool = True
    arviz: bool = False
    run_seed: int = None

    def __call__(self, assessment):
        files = _write_sample(Path(self.stage), assessment, self.stems[assessment.sample.sample],
                              self.plots, self.arviz, self.run_seed)
        for r in assessment.results:
            r.chain = r.log_prob = r.draws = r.grid = None
        return assessment, files


class SpilledList:
    """An append-only sequence kept on disk (pickles in one file), iterable any number of
    times: the finished samples of a batch, so memory does not grow with the rows."""

    def __init__(self, path):
        self.path = Path(path)
        self._n = 0
        self.path.write_bytes(b"")

    def append(self, item):
        # Opened per item: no file handle outlives an interrupted run.
        with open(self.path, "ab") as fh:
            pickle.dump(item, fh, protocol=pickle.HIGHEST_PROTOCOL)
        self._n += 1

    def __len__(self):
        return self._n

    def __iter__(self):
        with open(self.path, "rb") as fh:
            for _ in range(self._n):
                yield pickle.load(fh)

    def delete(self):
        self.path.unlink(missing_ok=True)


def write_summary(folder, assessments, options, input_path=None, skipped=(), files=None,
                  plots=True, stems=None, posterior_files=None):
    """Write ``summary.json`` and ``summary.md`` into the staged ``folder``.

    ``assessments`` is any re-iterable sequence (a list, or a :class:`SpilledList`):
    ``summary.json`` is streamed a hundred samples at a time, byte for byte what
    ``json.dumps(assessment_json(...), indent=2)`` gives. ``files`` maps each sample name to
    the relative paths of its files (``"files"`` in summary.json); ``stems`` maps it to its
    file-name stem (default :func:`file_stems` of the assessed names), for the figure links of
    ``summary.md``; ``posterior_files`` (:func:`.chains.posterior_files_entry`) says once
    whether the ArviZ posterior files were written, and if not why (``"posterior_files"`` in
    summary.json, a line in summary.md)."""
    from .summary import assessment_json, markdown_lines

    data = assessment_json([], options, input_path, skipped)
    if files is not None:
        data["files"] = {name: list(paths) for name, paths in files.items()}
    if posterior_files is not None:
        data["posterior_files"] = dict(posterior_files)
    with open(folder.path("summary.json"), "w", encoding="utf-8") as fh:
        if len(assessments) == 0:
            fh.write(json.dumps(data, indent=2) + "\n")
        else:
            marker = "\0samples\0"
            head, tail = json.dumps({**data, "samples": [marker]}, indent=2).split(
                "    " + json.dumps(marker))
            fh.write(head)
            first = True
            for chunk in chunks(assessments, 100):
                for item in assessment_json(chunk, options, input_path, skipped)["samples"]:
                    fh.write(("" if first else ",\n") + "    "
                             + json.dumps(item, indent=2).replace("\n", "\n    "))
                    first = False
            fh.write(tail + "\n")
    if stems is None:
        stems = file_stems([a.sample.sample for a in assessments])
    with open(folder.path("summary.md"), "w", encoding="utf-8") as fh:
        for i, line in enumerate(markdown_lines(assessments, data, options.threshold, plots,
                                                stems)):
            fh.write(line if i == 0 else "\n" + line)
    return ["summary.json", "summary.md"]


def check_output_folder(out, force=False):
    """Check that ``out`` can take a report (see :meth:`ReportFolder.check`); creates
    nothing."""
    return ReportFolder(out, force).check()


def write_report(assessments, out, options, input_path=None, plots=True, force=False,
                 skipped=(), arviz=None):
    """Write a whole report folder at once (the library's one-call form).

    Returns the paths written (the manifest last). The folder is staged and renamed into
    place, see :class:`ReportFolder`. ``arviz``: each run's ArviZ InferenceData file
    ``chains/<stem>_<family>.nc`` too, as ``assess`` does: None (default) when the
    ``phasefit[arviz]`` extra is installed, True always (a :class:`PhasefitError` naming the
    install command when the extra is missing), False never."""
    from .chains import resolve_arviz

    arviz, posterior_files = resolve_arviz(arviz, f"arviz={arviz}")
    folder = ReportFolder(out, force).check()
    stems = file_stems([a.sample.sample for a in assessments])
    files = {}
    with folder.staging():
        for a in assessments:
            files[a.sample.sample] = write_sample_files(folder, a, stems[a.sample.sample],
                                                        plots, arviz, options.seed)
        write_summary(folder, assessments, options, input_path, skipped, files, plots, stems,
                      posterior_files)
        written = folder.files()
    return [folder.out / rel for rel in written] + [folder.out / MANIFEST]
