"""A DDS domain id of this host that no other process is using, for tests
that start private servers: claimed by an exclusive flock on
${TMPDIR:-/tmp}/fieldsim-dds-domain-<id>.lock held for the life of this
process — the same lock files, the same ids (1..232) as the C tests' and
rigs' fs_dds_private_domain (server/dds/dds_domain.h), so C and Python runs
side by side never share a domain. FIELDSIM_TEST_DOMAIN overrides it."""
import fcntl
import os

FIRST, COUNT = 1, 232  # what Cyclone's default port mapping allows; 0 is left to deployments
_claim = []  # (id, fd): the fd stays open, or the claim would end


def private_domain():
    env = os.environ.get("FIELDSIM_TEST_DOMAIN")
    if env:
        return int(env)
    if _claim:
        return _claim[0][0]
    base = os.environ.get("TMPDIR") or "/tmp"
    start = (os.getpid() * 2654435761) & 0xFFFFFFFF
    for i in range(COUNT):
        d = FIRST + (start + i) % COUNT
        try:
            fd = os.open(os.path.join(base, "fieldsim-dds-domain-%d.lock" % d),
                         os.O_RDONLY | os.O_CREAT, 0o666)  # not inherited (PEP 446)
        except OSError:
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        _claim.append((d, fd))
        return d
    return FIRST + os.getpid() % COUNT  # every id taken: claimed by nobody
