"""Rebuilding the index of an unindexed run bag: the one implementation that the analysis tools
(runs.load_run with reindex=True), the sweep tools' bag reader (cemsac_sweep.bagstate) and
run_one (before it resumes a run) all use.

A rosbag 2.0 file is a file header, the chunks (each followed by its index records), then the
index: connection records and chunk info records, which the header's `index_pos` points at.
A bag is unindexed when the header says index_pos 0 (a writer was killed while it appended
chunks: rosbag clears index_pos before it appends) or when the index is cut or damaged (the
file was truncated after its chunks, a copy stopped short). `rosbag reindex` (rosbag's Bag.reindex)
rereads the chunks; but where the file ends inside the index, its scan past the last chunk
trips over the cut index records and it drops the last chunk, or every chunk when it cannot
read the first connection record. Here the copy is cut at index_pos first when the header
points inside the file: everything before index_pos is chunks, so every complete chunk is kept.

reindexed_copy(path) reads a repaired copy and never touches the original; repair_in_place(path)
replaces the original with a verified repaired copy atomically, keeping the original bytes as
NAME.orig.bag (the name `rosbag reindex` gives its backups, which the analysis tools skip).
"""

import os
import shutil
import struct
import tempfile

try:
    import rosbag
    from rosbag.bag import ROSBagEncryptException, ROSBagEncryptNotSupportedException
except ImportError:  # pragma: no cover - reported by the callers
    rosbag = None

_MAGIC = b'#ROSBAG V2.0\n'
_OP_FILE_HEADER = 0x03


class ReindexError(Exception):
    """A bag that cannot be reindexed; str() says why."""


def header_index_pos(path):
    """The index position the bag's file header records (0: unindexed), or None when the file
    does not start with a readable rosbag 2.0 file header."""
    try:
        with open(path, 'rb') as f:
            if f.read(len(_MAGIC)) != _MAGIC:
                return None
            raw = f.read(4)
            if len(raw) != 4:
                return None
            (length,) = struct.unpack('<I', raw)
            header = f.read(length)
    except OSError:
        return None
    if len(header) != length:
        return None
    fields, i = {}, 0
    while i + 4 <= len(header):
        (n,) = struct.unpack('<I', header[i:i + 4])
        name, _, value = header[i + 4:i + 4 + n].partition(b'=')
        fields[name] = value
        i += 4 + n
    op, pos = fields.get(b'op'), fields.get(b'index_pos')
    if op is None or len(op) != 1 or op[0] != _OP_FILE_HEADER or pos is None or len(pos) != 8:
        return None
    return struct.unpack('<Q', pos)[0]


def _reindex_file(path):
    """Rebuild the index of the file at path in place (a copy: the caller's)."""
    pos = header_index_pos(path)
    size = os.path.getsize(path)
    if pos and pos < size:
        # the file ends inside its index (or the index is damaged): the chunks end at index_pos
        with open(path, 'r+b') as f:
            f.truncate(pos)
    bag = rosbag.Bag(path, 'a', allow_unindexed=True)
    try:
        for _ in bag.reindex():
            pass
    except (ROSBagEncryptNotSupportedException, ROSBagEncryptException):
        raise
    except Exception:  # a truncated last record ends the scan, as in `rosbag reindex`
        pass
    finally:
        bag.close()


def count_messages(path):
    """Open an (indexed) bag and read every message's record; returns the number of messages.
    Raises whatever rosbag raises for a bag that does not read whole."""
    with rosbag.Bag(path, 'r') as bag:
        n = 0
        for _ in bag.read_messages(raw=True):
            n += 1
        if n != bag.get_message_count():
            raise ReindexError('its index lists %d messages, %d read'
                               % (bag.get_message_count(), n))
        return n


def reindexed_copy(path, dest=None):
    """Copy an unindexed bag and rebuild the copy's index; the original is not touched.

    dest: the copy's path (default: the bag's name in a new temporary folder). Returns (the
    temporary folder to remove, or None when dest was given; the copy's path).
    """
    if rosbag is None:
        raise ReindexError('cannot import the rosbag Python module; install python3-rosbag')
    tmpdir = None
    if dest is None:
        tmpdir = tempfile.mkdtemp(prefix='cemsac_reindex_')
        dest = os.path.join(tmpdir, os.path.basename(path))
    copy = dest
    try:
        shutil.copyfile(path, copy)
        _reindex_file(copy)
    except BaseException:
        if tmpdir:
            shutil.rmtree(tmpdir, ignore_errors=True)
        else:
            _remove(copy)
        raise
    return tmpdir, copy


def _remove(path):
    try:
        os.remove(path)
    except OSError:
        pass


def backup_name(path):
    """NAME.orig.bag beside NAME.bag, or NAME.orig-2.bag ... when that exists already."""
    stem = path[:-4] if path.endswith('.bag') else path
    candidate = stem + '.orig.bag'
    n = 2
    while os.path.lexists(candidate):
        candidate = '%s.orig-%d.bag' % (stem, n)
        n += 1
    return candidate


def repair_in_place(path):
    """Reindex an unindexed bag and put the repaired file in its place.

    The repaired copy is made beside the bag (same file system), verified (it opens indexed and
    every message it lists reads) and synced before anything changes; then the original is kept
    as NAME.orig.bag (a hard link, so that the bag's name always holds one of the two) and the
    copy replaces it with one rename. Only for a bag that no process writes now.
    Returns (the backup's path, the number of messages). Raises ReindexError (nothing changed)
    when the copy holds no message or does not verify.
    """
    folder = os.path.dirname(os.path.abspath(path))
    # beside the bag (one file system, so the rename is atomic), named so that nothing takes a
    # copy a killed repair left for a bag (not *.bag; the next repair replaces it)
    copy = os.path.join(folder, '.%s.reindex-tmp' % os.path.basename(path))
    try:
        try:
            reindexed_copy(path, dest=copy)
            count = count_messages(copy)
        except ReindexError:
            raise
        except Exception as e:
            raise ReindexError('the reindexed copy does not read (%s: %s)'
                               % (type(e).__name__, str(e).strip()))
        if count == 0:
            raise ReindexError('the reindexed copy holds no message (no complete chunk)')
        with open(copy, 'rb') as f:
            os.fsync(f.fileno())
        backup = backup_name(path)
        try:
            os.link(path, backup)
        except OSError:  # a file system without hard links
            shutil.copy2(path, backup)
        os.replace(copy, path)
        try:
            dfd = os.open(folder, os.O_RDONLY)
            try:
                os.fsync(dfd)
            finally:
                os.close(dfd)
        except OSError:
            pass
        return backup, count
    finally:
        _remove(copy)
