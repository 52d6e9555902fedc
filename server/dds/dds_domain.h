/* dds_domain.h — a DDS domain id of this host that no other process is
 * using, for the tests and rigs that start private servers.
 *
 * Why: tests and rigs run side by side (ctest -j, several rigs, several
 * people on one machine), each with its own fieldsimd on loopback, and two
 * of them on one domain id see each other's servers and instances. Ids
 * derived from the pid alone collide now and then. So a process claims an
 * id by holding an exclusive flock(2) on
 * ${TMPDIR:-/tmp}/fieldsim-dds-domain-<id>.lock for as long as it lives:
 * the kernel drops the lock when the process ends, however it ends, so a
 * crashed run never keeps an id. The Python tests claim ids the same way
 * (tests/gateway/gwclient.py, private_domain), so C and Python runs do not
 * meet either.
 *
 * Threading: any thread; the first call claims, later calls return the
 * same id. A child made by fork() shares the claim (the same open file). */
#ifndef FS_DDS_DOMAIN_H
#define FS_DDS_DOMAIN_H

/* Ids 1..232: what Cyclone's default port mapping allows (0 is the
 * default domain, left to real deployments). */
#define FS_DDS_PRIVATE_DOMAIN_FIRST 1
#define FS_DDS_PRIVATE_DOMAIN_COUNT 232

/* The id this process claimed (claiming one on the first call), or, when
 * every id is claimed or the lock directory is unusable, one derived from
 * the pid (claimed by nobody: the old behaviour). */
int fs_dds_private_domain(void);

#endif
