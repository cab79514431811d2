"""One isolated training run: the entry point that `run_one`, the local engine and the slurm
engine all call.

A run owns, beside its bag DIR/.../sSEED.bag (checkpoint sSEED.ckpt, written by the trainer):
  sSEED.run/lock           flock()ed while the run executes: a second runner refuses (EXIT_BUSY)
  sSEED.run/run.log        roslaunch's output, every session appended
  sSEED.run/ros/           ROS_HOME and ROS_LOG_DIR of the run's master and nodes
  sSEED.run/overrides.yaml the hyperparameter overrides (train.launch config:=)
  sSEED.run/sessions.jsonl one JSON line per session: start-up seconds, outcome, exit status
  sSEED.orig.bag           the original of a bag that was not indexed (killed during a commit,
                           cut inside its index), kept when run_one reindexed the bag in place
                           before resuming the run

Isolation: every session starts its own rosmaster on a free port and checks (getPid) that the
master answering there is its own child before launching anything, so two runs never share a
master or an /env server, and the default master (11311) is never used. Every process of the
run carries CEMSAC_RUN=<bag> in its environment; processes a killed earlier session left behind
are found by it and stopped before the run continues.

Outcome: roslaunch exits 0 even when the required trainer fails, so the exit status is read from
the run itself: the bag's /cemsac/run_end (bagstate), and, when the session wrote no run_end,
the trainer's exit code as roslaunch reports it.

Stopping: SIGTERM, SIGINT or SIGHUP to the runner sends SIGINT to the trainer, which stops at
the next episode boundary, closes the bag and keeps its last checkpoint; roslaunch then stops
the env server because the trainer is a required node. A second signal (more than 3 s after
the first: copies of one stop request arrive together), or stop_timeout seconds without an
exit, kills what is left.
"""

import ctypes
import errno
import fcntl
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
import xmlrpc.client

import yaml

from cemsac_analysis import reindex as _reindex

from . import bagstate, stops
from .spec import config_differences

# stops.catch_early() first: a stop signal during run_one's imports ends it as interrupted
RUN_ONE = ('import sys; from cemsac_sweep import stops; stops.catch_early(); '
           'from cemsac_sweep.cli import run_one_main; sys.exit(run_one_main())')


def run_one_command(manifest, index):
    """The command line of the run entry point for one manifest entry (both engines)."""
    return [sys.executable, '-c', RUN_ONE, '--manifest', manifest, '--index', str(index),
            '--quiet']


RUN_ENV = 'CEMSAC_RUN'
_PR_SET_PDEATHSIG = 1


def _die_with_parent():
    """preexec_fn: SIGTERM this child when its parent dies (a SIGKILLed sweep stops its runs)."""
    try:
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


def stem(bag):
    return bag[:-4] if bag.endswith('.bag') else bag


def run_dir(bag):
    return stem(bag) + '.run'


def checkpoint_of(bag):
    return stem(bag) + '.ckpt'


def free_port():
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.bind(('127.0.0.1', 0))
    port = s.getsockname()[1]
    s.close()
    return port


def _environ(pid):
    try:
        with open('/proc/%d/environ' % pid, 'rb') as f:
            return f.read().split(b'\0')
    except OSError:
        return []


def processes_of_run(bag):
    """pids of live processes whose environment says they belong to this run."""
    tag = ('%s=%s' % (RUN_ENV, bag)).encode()
    me = os.getpid()
    found = []
    for name in os.listdir('/proc'):
        if name.isdigit() and int(name) != me and tag in _environ(int(name)):
            found.append(int(name))
    return found


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # a zombie is not alive
    try:
        with open('/proc/%d/stat' % pid) as f:
            return f.read().rsplit(')', 1)[1].split()[0] != 'Z'
    except OSError:
        return False


def kill_run_processes(bag, log, sig=signal.SIGKILL, what='left behind by an earlier session'):
    pids = processes_of_run(bag)
    for pid in pids:
        try:
            os.kill(pid, sig)
        except OSError:
            pass
    if pids:
        log('run_one: stopped %d process(es) of this run %s (pids %s)'
            % (len(pids), what, ', '.join(map(str, pids))))
    end = time.time() + 10
    while time.time() < end and any(_alive(p) for p in pids):
        time.sleep(0.05)
    return pids


def is_running(bag):
    """True while a runner holds the run's lock (a POSIX lock: F_GETLK asks without taking it,
    so asking never makes a starting runner think the run is busy)."""
    path = os.path.join(run_dir(bag), 'lock')
    try:
        fd = os.open(path, os.O_RDWR)
    except OSError:
        return False
    try:
        # struct flock on Linux x86_64/aarch64: short type, short whence, off_t start, off_t len,
        # pid_t pid (+ padding)
        query = struct.pack('hhqqi4x', fcntl.F_WRLCK, os.SEEK_SET, 0, 0, 0)
        answer = fcntl.fcntl(fd, fcntl.F_GETLK, query)
        return struct.unpack('hhqqi4x', answer)[0] != fcntl.F_UNLCK
    except OSError:
        return False
    finally:
        os.close(fd)


def process_start_time():
    """When this process was started (exec), as time.time(): /proc's start time (clock ticks
    since boot) against /proc/uptime, so that a run's start-up includes the interpreter's."""
    try:
        with open('/proc/self/stat') as f:
            ticks = int(f.read().rsplit(')', 1)[1].split()[19])
        with open('/proc/uptime') as f:
            uptime = float(f.read().split()[0])
        return time.time() - (uptime - ticks / os.sysconf('SC_CLK_TCK'))
    except (OSError, ValueError, IndexError):
        return time.time()


def _file_id(path):
    try:
        st = os.stat(path)
        return (st.st_ino, st.st_size, st.st_mtime_ns)
    except OSError:
        return None


class Runner:
    """Executes one manifest entry (see spec.Spec.runs) and returns the exit status."""

    REPEAT_WINDOW = 3.0

    def __init__(self, run, echo=False, log=None, startup_timeout=180.0, stop_timeout=180.0):
        self.run = run
        self.bag = os.path.abspath(run['bag'])
        self.dir = run_dir(self.bag)
        self.echo = echo
        self._log_fn = log
        self.startup_timeout = startup_timeout
        self.stop_timeout = stop_timeout
        self.stop_requested = 0
        self.stop_time = None
        self.launch = None
        self.master = None
        self.node_pids = {}
        self.fatal = []
        self.exit_codes = {}
        self.timing = {}

    # ------------------------------------------------------------------ helpers
    def log(self, msg):
        if self._log_fn:
            self._log_fn(msg)
        else:
            sys.stderr.write(msg + '\n')
            sys.stderr.flush()

    def _env(self, port):
        env = dict(os.environ)
        env.pop('ROS_NAMESPACE', None)
        ros = os.path.join(self.dir, 'ros')
        env.update({'ROS_MASTER_URI': 'http://localhost:%d' % port, 'ROS_HOSTNAME': 'localhost',
                    'ROS_HOME': ros, 'ROS_LOG_DIR': os.path.join(ros, 'log'), RUN_ENV: self.bag,
                    'PYTHONUNBUFFERED': '1'})
        env.pop('ROS_IP', None)
        return env

    def _request_stop(self, signum, _frame):
        # the same stop often arrives twice (Slurm signals the job step and the batch shell
        # forwards its own copy; a terminal sends SIGINT to a whole group): a signal within
        # REPEAT_WINDOW seconds of the first is the same request, a later one means "kill now"
        if self.stop_time is not None and time.time() - self.stop_time < self.REPEAT_WINDOW:
            return
        self.stop_requested += 1
        if self.stop_time is None:
            self.stop_time = time.time()
        if self.stop_requested == 1:
            self.log('run_one: %s received: stopping the trainer cleanly (bag closed, checkpoint '
                     'kept)' % signal.Signals(signum).name)
            self._signal_trainer(signal.SIGINT)
        else:
            self.log('run_one: second signal: killing the run now (the last checkpoint stays)')
            self._kill_all()

    def _signal_trainer(self, sig):
        pid = self.node_pids.get('/cemsac_trainer')
        if pid and _alive(pid):
            try:
                os.kill(pid, sig)
                return
            except OSError:
                pass
        if self.launch and self.launch.poll() is None:
            try:
                self.launch.send_signal(sig)
            except OSError:
                pass

    def _kill_all(self):
        for pid in list(self.node_pids.values()):
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        for p in (self.launch, self.master):
            if p and p.poll() is None:
                try:
                    p.kill()
                except OSError:
                    pass

    def _lock(self):
        os.makedirs(self.dir, exist_ok=True)
        self.lock_file = open(os.path.join(self.dir, 'lock'), 'a+')
        try:
            fcntl.lockf(self.lock_file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno not in (errno.EAGAIN, errno.EACCES):
                raise
            self.lock_file.seek(0)
            holder = self.lock_file.read().strip()
            self.lock_file.close()
            return holder or 'another process'
        self.lock_file.seek(0)
        self.lock_file.truncate()
        self.lock_file.write('pid %d on %s since %s\n' % (os.getpid(), socket.gethostname(),
                                                          time.strftime('%Y-%m-%d %H:%M:%S')))
        self.lock_file.flush()
        return None

    def _start_master(self):
        for attempt in range(5):
            port = free_port()
            env = self._env(port)
            os.makedirs(env['ROS_LOG_DIR'], exist_ok=True)
            master = subprocess.Popen(['rosmaster', '--core', '-p', str(port)], env=env,
                                      stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, preexec_fn=_die_with_parent)
            proxy = xmlrpc.client.ServerProxy('http://localhost:%d' % port)
            end = time.time() + 30
            while time.time() < end and master.poll() is None and not self.stop_requested:
                try:
                    code, _, pid = proxy.getPid('/run_one')
                    if code == 1 and pid == master.pid:
                        self.master, self.port, self.proxy = master, port, proxy
                        return True
                    if code == 1:
                        break  # someone else's master took the port: try another
                except (OSError, xmlrpc.client.Error):
                    pass
                time.sleep(0.05)
            if master.poll() is None:
                master.terminate()
                master.wait(10)
            if self.stop_requested:
                return False
            self.log('run_one: the master on port %d did not come up (attempt %d); trying '
                     'another port' % (port, attempt + 1))
        return False

    def _node_pid(self, name):
        try:
            code, _, uri = self.proxy.lookupNode('/run_one', name)
            if code != 1:
                return None
            code, _, pid = xmlrpc.client.ServerProxy(uri).getPid('/run_one')
            return pid if code == 1 else None
        except (OSError, xmlrpc.client.Error):
            return None

    def _trainer_up(self):
        """True once the trainer publishes /cemsac/config (it is configured and connected)."""
        try:
            code, _, state = self.proxy.getSystemState('/run_one')
        except (OSError, xmlrpc.client.Error):
            return False
        # as a nodelet (transport:=nodelet) the trainer's topics are its manager's
        return code == 1 and any(t == '/cemsac/config' and ('/cemsac_trainer' in nodes or
                                                            '/cemsac_manager' in nodes)
                                 for t, nodes in state[0])

    def _pump(self, stream, log_file):
        died = re.compile(r'process has died \[pid (\d+), exit code (-?\d+), cmd (\S+)')
        for line in stream:
            log_file.write(line)
            log_file.flush()
            if self.echo:
                sys.stdout.write(line)
                sys.stdout.flush()
            m = died.search(line)
            if m:
                self.exit_codes[m.group(3)] = int(m.group(2))
            if 'FATAL' in line or 'cemsac_trainer: error' in line:
                self.fatal.append(re.sub(r'\x1b\[[0-9;]*m', '', line).strip())

    def _launch_args(self, resume, overrides_path):
        r = self.run
        # env_arg: the task file of a task that is not built in (manifests written before task
        # files existed have only env)
        args = ['env:=%s' % (r.get('env_arg') or r['env']), 'algo:=%s' % r['algo'], 'profile:=%s' % r['profile'],
                'seed:=%d' % r['seed'], 'budget:=%d' % r['budget'], 'bag:=%s' % self.bag,
                'record:=true', 'resume:=%s' % ('true' if resume else 'false'),
                # a fresh start here is run_one's decision (no bag, an empty one, or no
                # checkpoint to continue from): the trainer may replace what is there
                'overwrite:=%s' % ('false' if resume else 'true'),
                'num_envs:=%d' % r['env_slots'], 'threads:=%d' % r['threads'],
                'contact_forces:=%s' % r['contact_forces'], 'config:=%s' % overrides_path,
                'env_timeout:=%g' % r['env_timeout']]
        return args

    def _record(self, entry):
        try:
            with open(os.path.join(self.dir, 'sessions.jsonl'), 'a') as f:
                f.write(json.dumps(entry, sort_keys=True) + '\n')
        except OSError:
            pass

    # ------------------------------------------------------------------ the run
    def execute(self):
        # start-up is counted from the process's exec: the interpreter and imports are part of
        # every run's overhead
        t0 = min(time.time(), process_start_time())
        old = {s: signal.signal(s, self._request_stop)
               for s in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)}
        try:
            early = stops.received()
            if early:
                # a stop that came while run_one was starting (its imports): nothing started
                self.log('run_one: %s: %s received while run_one was starting; not starting '
                         'the run (interrupted, resumable)'
                         % (self.run['id'], signal.Signals(early[0]).name))
                return bagstate.EXIT_INTERRUPTED
            return self._execute(t0)
        finally:
            for s, h in old.items():
                signal.signal(s, h)

    def _execute(self, t0):
        holder = self._lock()
        if holder:
            self.log('run_one: %s is running already (%s); not starting it twice'
                     % (self.run['id'], holder))
            return bagstate.EXIT_BUSY
        try:
            return self._execute_locked(t0)
        finally:
            self.lock_file.close()

    def _execute_locked(self, t0):
        kill_run_processes(self.bag, self.log)
        before = bagstate.read_state(self.bag)
        ckpt = checkpoint_of(self.bag)
        if before.reindexed and before.state not in (bagstate.FINISHED, bagstate.UNREADABLE):
            before = self._repair(before)
        if before.state == bagstate.UNREADABLE:
            self.log('run_one: %s: %s; move the file away to start the run afresh'
                     % (self.bag, before.reason))
            return bagstate.EXIT_REFUSED
        resume = False
        if before.state not in (bagstate.MISSING, bagstate.EMPTY):
            diffs = config_differences(self.run, before)
            if diffs:
                self.log('run_one: refused: %s was made with another configuration than the one '
                         'asked for:\n  %s\nMove the run away (bag, .ckpt, .run) or restore the '
                         'spec; runs are never mixed.' % (self.bag, '\n  '.join(diffs)))
                return bagstate.EXIT_REFUSED
            if before.state == bagstate.FINISHED:
                self.log('run_one: %s: already %s' % (self.run['id'], before.describe()))
                return bagstate.EXIT_FINISHED
            resume = os.path.exists(ckpt)
        if self.stop_requested:
            return bagstate.EXIT_INTERRUPTED
        overrides_path = os.path.join(self.dir, 'overrides.yaml')
        with open(overrides_path + '.tmp', 'w') as f:
            f.write('# hyperparameter overrides of %s (written by run_one)\n' % self.run['id'])
            if self.run['overrides']:
                yaml.safe_dump(self.run['overrides'], f, default_flow_style=False)
        os.replace(overrides_path + '.tmp', overrides_path)
        self.log('run_one: %s: %s' % (self.run['id'], 'resuming from %s (%s)'
                                      % (ckpt, before.describe()) if resume else 'starting'))
        bag_before = _file_id(self.bag)

        if not self._start_master():
            if self.stop_requested:
                return bagstate.EXIT_INTERRUPTED
            self.log('run_one: could not start a private ROS master')
            return bagstate.EXIT_FAILED
        self.timing['master_s'] = time.time() - t0
        try:
            code = self._launch_and_wait(t0, resume, overrides_path, bag_before)
        finally:
            self._stop_master()
        return code

    def _repair(self, before):
        """The bag is not indexed (killed during a commit, or cut inside its index) and no
        process writes it (the run's lock is held, leftovers were stopped): put a verified
        reindexed copy in its place (the original kept as .orig.bag), so that the trainer
        resumes from every chunk the file holds. Returns the bag's state afterwards."""
        try:
            backup, count = _reindex.repair_in_place(self.bag)
        except (_reindex.ReindexError, OSError) as e:
            self.log('run_one: %s is not indexed and could not be reindexed (%s); read as: %s'
                     % (self.bag, e, before.describe()))
            return before
        self.log('run_one: %s was not indexed (killed during a commit, or cut inside its '
                 'index): reindexed it in place, %d messages; the original is kept as %s'
                 % (self.bag, count, backup))
        return bagstate.read_state(self.bag)

    def _launch_and_wait(self, t0, resume, overrides_path, bag_before):
        env = self._env(self.port)
        cmd = ['roslaunch', '--skip-log-check', 'cemsac_ros', 'train.launch'] + \
            self._launch_args(resume, overrides_path)
        log_file = open(os.path.join(self.dir, 'run.log'), 'a')
        log_file.write('\n==== %s run_one session (%s): %s\n'
                       % (time.strftime('%Y-%m-%d %H:%M:%S'), 'resume' if resume else 'fresh',
                          ' '.join(cmd)))
        log_file.flush()
        self.launch = subprocess.Popen(cmd, env=env, stdin=subprocess.DEVNULL,
                                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                       text=True, errors='replace', preexec_fn=_die_with_parent)
        pump = threading.Thread(target=self._pump, args=(self.launch.stdout, log_file),
                                daemon=True)
        pump.start()
        up = False
        while self.launch.poll() is None:
            if not up:
                if self._trainer_up():
                    up = True
                    self.timing['startup_s'] = time.time() - t0
                    for name in ('/cemsac_trainer', '/env'):
                        pid = self._node_pid(name)
                        if pid:
                            self.node_pids[name] = pid
                    if self.stop_requested:  # a stop that came before the trainer's pid was known
                        self._signal_trainer(signal.SIGINT)
                elif '/cemsac_trainer' not in self.node_pids:
                    pid = self._node_pid('/cemsac_trainer')
                    if pid:
                        self.node_pids['/cemsac_trainer'] = pid
                if not up and time.time() - t0 > self.startup_timeout and not self.stop_requested:
                    self.log('run_one: the trainer did not come up within %.0f s; see %s'
                             % (self.startup_timeout, os.path.join(self.dir, 'run.log')))
                    self._signal_trainer(signal.SIGINT)
                    self.stop_requested = 1
                    self.stop_time = time.time()
            if self.stop_time and time.time() - self.stop_time > self.stop_timeout:
                self.log('run_one: the run did not stop within %.0f s; killing it'
                         % self.stop_timeout)
                self._kill_all()
            time.sleep(0.1)
        pump.join(10)
        log_file.close()
        t_end = time.time()
        # whatever roslaunch left (it was killed, say): stop it by pid
        self._stop_master()
        kill_run_processes(self.bag, self.log, what='still running after roslaunch exited')

        after = bagstate.read_state(self.bag)
        wrote = _file_id(self.bag) != bag_before
        # the trainer's status: its process's, or (transport:=nodelet) its nodelet manager's
        trainer_code = next((c for cmd, c in self.exit_codes.items()
                             if 'cemsac_trainer' in cmd or 'cemsac_nodelet_manager' in cmd), None)
        state, reason = after.state, after.reason
        if not wrote or after.state in (bagstate.MISSING, bagstate.EMPTY, bagstate.KILLED):
            if trainer_code not in (None, 0) or self.fatal:
                state = bagstate.FAILED
                reason = self.fatal[-1] if self.fatal else 'the trainer exited with %s' \
                    % trainer_code
            elif not wrote:
                state = bagstate.FAILED if not self.stop_requested else bagstate.INTERRUPTED
                reason = 'the session ended without writing to the bag; see %s' \
                    % os.path.join(self.dir, 'run.log')
        code = bagstate.STATE_EXIT[state]
        if state == bagstate.FAILED and code != bagstate.EXIT_FAILED:
            code = bagstate.EXIT_FAILED
        bag_mtime = os.path.getmtime(self.bag) if os.path.exists(self.bag) else t_end
        entry = {'start': t0, 'end': time.time(), 'resume': resume, 'state': state,
                 'reason': reason, 'exit': code, 'total_steps': after.total_steps,
                 'budget': after.budget, 'port': self.port, 'host': socket.gethostname(),
                 'teardown_s': max(0.0, time.time() - bag_mtime), 'pid': os.getpid()}
        entry.update(self.timing)
        self._record(entry)
        startup = self.timing.get('startup_s')
        self.log('run_one: %s: %s%s; exit %d' % (
            self.run['id'], state, ' (%s)' % reason if reason else '',
            code) + (' [start-up %.2f s]' % startup if startup is not None else ''))
        return code

    def _stop_master(self):
        if self.master and self.master.poll() is None:
            self.master.send_signal(signal.SIGINT)
            try:
                self.master.wait(10)
            except subprocess.TimeoutExpired:
                self.master.kill()
                self.master.wait(10)
