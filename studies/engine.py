"""Where the studies' tasks run: Dask, on this machine's cores by default, on a running Dask
scheduler, or on Slurm jobs.

Local (the default): Dask's threaded scheduler in this process, `--jobs` tasks at once (each task
starts one single-thread process); nothing listens on the network. Dask distributed's in-process
cluster is not used for this: in Debian's distributed 2022.12 LocalCluster(processes=False,
dashboard_address=None) still starts an HTTP server on all interfaces for its scheduler (port
8787) and one for each worker (measured with ss -ltnp; dask/distributed issues 7207 and 8136).

`--scheduler ADDRESS` sends the same tasks to a running Dask scheduler (tcp://HOST:PORT); this
process connects to it and listens on nothing. `--slurm FILE` starts a Dask scheduler here and
its workers as Slurm jobs (dask-jobqueue's SLURMCluster; FILE as studies/slurm-example.toml): one
single-thread worker per core, the job script written beside FILE before anything is
submitted; the scheduler listens on FILE's `listen` address, loopback unless named there, and
the log says where. A worker lost mid-task (node failure, a job's time limit, SIGKILL) has its
task run again on another; the store makes a fill resume from its checkpoint (studies/batch.py).
Tasks name their files by path, so the workers must see the project and the output folders at
the same paths: a shared filesystem, as on a cluster.
"""
import dataclasses
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SLURM_KEYS = {"listen": "127.0.0.1", "queue": None, "account": None, "jobs": 1, "cores": None, "memory": None,
              "walltime": "04:00:00", "job_extra": []}
"""--slurm FILE's keys and defaults (None: required, or for queue and account the site's default)"""
WITH_PARENT = ["setpriv", "--pdeathsig", "KILL"]
"""prefix of a task's command: the process is killed when the task's thread dies (its worker lost),
so that a task run again never meets the first run's process still writing"""


@dataclasses.dataclass(frozen=True)
class Where:
    """Where tasks run: `jobs` at once on this machine (None: its cores), or on the scheduler at
    address `scheduler`, or on the Slurm jobs of the file `slurm`."""
    jobs: int = None
    scheduler: str = None
    slurm: str = None


def add_options(ap):
    """Add --jobs, --scheduler and --slurm to the argparse parser `ap`."""
    ap.add_argument("-j", "--jobs", type=int, help=f"tasks at once on this machine (default: its {os.cpu_count()} "
                                                   "cores); with --scheduler or --slurm the cluster's workers decide")
    cluster = ap.add_mutually_exclusive_group()
    cluster.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://HOST:PORT) to send the "
                                             "tasks to (default: this machine, with no network listener)")
    cluster.add_argument("--slurm", metavar="FILE", help="run the tasks on Slurm jobs as FILE (TOML: listen, queue, "
                                                         "account, jobs, cores, memory, walltime, job_extra) says")


def where(args):
    """Return the Where of the options of add_options, checked."""
    from yade_scripts import validate
    if args.jobs is not None:
        validate.number("--jobs", args.jobs, lo=1, hi=1024, integer=True)
    if args.scheduler is not None and "://" not in args.scheduler:
        raise validate.InputError(f"--scheduler: {args.scheduler!r} is not an address like tcp://HOST:PORT")
    if args.slurm is not None:
        slurm_config(args.slurm)
        if shutil.which("sbatch") is None:
            raise validate.InputError("--slurm: no sbatch on this machine (run the study on the cluster's login node)")
    return Where(args.jobs, args.scheduler, args.slurm)


def slurm_config(path):
    """Return the keys of a --slurm file with their defaults; raise InputError on a bad one."""
    import tomllib

    from yade_scripts import validate
    path = Path(path)
    if not path.is_file():
        raise validate.InputError(f"--slurm: {str(path)!r} is not a file")
    try:
        cfg = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise validate.InputError(f"--slurm: {path}: {e}") from None
    validate.known_keys("--slurm", cfg, SLURM_KEYS)
    cfg = {**SLURM_KEYS, **cfg}
    for k in ("cores", "memory"):
        if cfg[k] is None:
            raise validate.InputError(f"--slurm: {path} has no {k} (cores per job, memory per job)")
    validate.number("--slurm jobs", cfg["jobs"], lo=1, hi=10000, integer=True)
    validate.number("--slurm cores", cfg["cores"], lo=1, hi=1024, integer=True)
    if not (isinstance(cfg["job_extra"], list) and all(isinstance(x, str) for x in cfg["job_extra"])):
        raise validate.InputError(f"--slurm job_extra: {cfg['job_extra']!r} is not a list of strings")
    return cfg


def slurm_cluster(path, say=print):
    """Start a Dask scheduler listening on the --slurm file's address and return its SLURMCluster
    (no job submitted yet); the job script each Slurm job runs is written to <FILE>.sbatch."""
    from dask_jobqueue import SLURMCluster
    cfg = slurm_config(path)
    host = cfg["listen"]
    cluster = SLURMCluster(cores=cfg["cores"], processes=cfg["cores"], memory=cfg["memory"],
                           walltime=cfg["walltime"], queue=cfg["queue"], account=cfg["account"],
                           job_extra_directives=cfg["job_extra"], python=sys.executable,
                           scheduler_options={"host": host, "dashboard_address": f"{host}:0"},
                           job_script_prologue=[f"export PYTHONPATH={ROOT}", "export OMP_NUM_THREADS=1"])
    script = Path(path).with_suffix(".sbatch")
    script.write_text(cluster.job_script())
    loopback = host in ("127.0.0.1", "localhost", "::1")
    say(f"engine: Dask scheduler listening on {cluster.scheduler_address} and its dashboard on {host} "
        + ("(loopback: workers on other nodes cannot reach it; set listen in the --slurm file)" if loopback
           else "(the address the --slurm file names)")
        + f"; {cfg['jobs']} Slurm job(s) of {cfg['cores']} single-thread workers, job script {script}")
    return cluster


def _call(f, *args):
    """Return (f(*args), None), or (None, the exception) if it raised one."""
    try:
        return f(*args), None
    except Exception as e:  # raised once every task has run: see run
        return None, e


def run(calls, where=Where(), say=print):
    """Run `calls` [(function, arg, ...)] as Dask tasks where `where` says, started in the order given
    (so that a queue runs its most needed tasks first); return their results in order. Every task
    runs; the first exception raised by one is raised after all are done."""
    import uuid

    import dask
    # Dask orders independent tasks by their keys (dask.order; a random one each without a name):
    # numbered keys start them in the order given, the uuid keeps them apart from another run's
    batch = uuid.uuid4().hex
    tasks = [dask.delayed(_call, pure=False)(*call, dask_key_name=f"task-{batch}-{i:06d}")
             for i, call in enumerate(calls)]
    if where.scheduler is None and where.slurm is None:
        jobs = where.jobs or os.cpu_count()
        say(f"engine: Dask threads in this process, {jobs} task(s) at once; no network listener")
        results = dask.compute(*tasks, scheduler="threads", num_workers=jobs)
    else:
        results = _on_cluster(tasks, where, say)
    errors = [e for _, e in results if e is not None]
    if errors:
        raise errors[0]
    return [r for r, _ in results]


def _on_cluster(tasks, where, say):
    """Compute `tasks` on the running scheduler or the Slurm jobs of `where`."""
    import contextlib

    import dask
    from distributed import Client

    from yade_scripts.validate import InputError
    with contextlib.ExitStack() as stack:
        if where.slurm:
            cluster = stack.enter_context(slurm_cluster(where.slurm, say))
            cluster.scale(jobs=slurm_config(where.slurm)["jobs"])
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = stack.enter_context(Client(where.scheduler, timeout=30))
            except OSError as e:
                raise InputError(f"--scheduler: no Dask scheduler answers at {where.scheduler} ({e})") from None
            workers = client.scheduler_info()["workers"]
            say(f"engine: Dask scheduler at {where.scheduler}, {len(workers)} worker(s); this process listens on nothing")
        return dask.compute(*tasks, scheduler=client)


def beside(folder, suffix):
    """Return the file named as `folder` plus `suffix` (its .log, its .lock) in the same parent. Not
    Path.with_suffix: a run name such as "corn-kn-factor-0.25-s1" holds dots, and would share
    "corn-kn-factor-0.log" with every other run whose name starts so."""
    folder = Path(folder)
    return folder.parent / f"{folder.name}{suffix}"


def run_process(cmd, log, cwd=None, env=None):
    """A task: run `cmd` in `cwd` with `env` added to the environment, its output (stdout and stderr)
    to the file `log`; return dict(exit, seconds, host)."""
    t0 = time.time()
    with open(log, "w") as out:
        code = subprocess.run(WITH_PARENT + list(cmd), cwd=cwd, env=dict(os.environ, **(env or {})), stdout=out,
                              stderr=subprocess.STDOUT).returncode
    return dict(exit=code, seconds=time.time() - t0, host=os.uname().nodename)


def stored_test(script, material, seed, folder, extra=(), same=()):
    """A task: run the calibration scene `script` (a path) on the material file `material` at `seed`
    into `folder`, its console to <folder>.log, unless `folder` holds a complete record of the same
    material (contact, rolling, particles), seed and meta values `same` {key: value}; return its
    meta.json."""
    from yade_scripts import materials, records
    want = materials.load(material)
    try:
        meta = records.read_meta(folder)
        if meta["seed"] == seed and all(meta["material"][k] == want[k] for k in ("contact", "rolling", "particles")) \
                and all(meta.get(k) == v for k, v in dict(same).items()):
            return meta
    except records.IncompleteRecord:
        pass
    folder = Path(folder)
    folder.parent.mkdir(parents=True, exist_ok=True)
    log = beside(folder, ".log")
    res = run_process(["/usr/bin/python3", str(script), "--material", str(material), "--out", str(folder),
                       "--seed", str(seed), "--force", *map(str, extra)], log)
    if res["exit"]:
        raise RuntimeError(f"{Path(script).name} {folder.name} failed (exit {res['exit']}; {log})")
    return records.read_meta(folder)
