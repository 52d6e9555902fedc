/* dds_domain.c — claim a private DDS domain id (dds_domain.h). */
#include "dds_domain.h"

#include <fcntl.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/file.h>
#include <unistd.h>

static pthread_mutex_t claim_mu = PTHREAD_MUTEX_INITIALIZER;
static int claimed; /* 0: none yet; the lock's fd stays open for the process's life */

static int try_claim(const char *dir, int id)
{
    char path[512];
    snprintf(path, sizeof path, "%s/fieldsim-dds-domain-%d.lock", dir, id);
    /* read-only: a lock file another user made (0644 under their umask)
     * can still be locked */
    int fd = open(path, O_RDONLY | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0)
        return -1;
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        close(fd);
        return -1;
    }
    return 0; /* fd kept: closing it would end the claim */
}

int fs_dds_private_domain(void)
{
    pthread_mutex_lock(&claim_mu);
    if (!claimed) {
        const char *dir = getenv("TMPDIR");
        if (!dir || !*dir)
            dir = "/tmp";
        /* start from a pid-dependent id so that runs rarely probe the
         * same locks in the same order */
        const unsigned start = (unsigned)getpid() * 2654435761u;
        for (int i = 0; i < FS_DDS_PRIVATE_DOMAIN_COUNT && !claimed; i++) {
            int id = FS_DDS_PRIVATE_DOMAIN_FIRST +
                     (int)((start + (unsigned)i) % FS_DDS_PRIVATE_DOMAIN_COUNT);
            if (try_claim(dir, id) == 0)
                claimed = id;
        }
        if (!claimed)
            claimed = FS_DDS_PRIVATE_DOMAIN_FIRST +
                      (int)((unsigned)getpid() % FS_DDS_PRIVATE_DOMAIN_COUNT);
    }
    int id = claimed;
    pthread_mutex_unlock(&claim_mu);
    return id;
}
