/* tests/faults/enospc_preload.c — a full disk on demand, for the fault tests
 * (tests/experiments/faults_test.cc): loaded with LD_PRELOAD, it makes every write to a file
 * whose path starts with $IM3HRL_FAULT_PREFIX fail with ENOSPC once $IM3HRL_FAULT_BYTES bytes
 * have been written to such files (a budget shared by them all, as a disk's space is). Without
 * both variables it changes nothing. A forked child continues from its parent's count. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

static const char* prefix = NULL;
static long long budget = -1;
static long long used = 0;

__attribute__((constructor)) static void ReadSettings(void) {
  const char* p = getenv("IM3HRL_FAULT_PREFIX");
  const char* b = getenv("IM3HRL_FAULT_BYTES");
  if (p != NULL && *p != '\0' && b != NULL) {
    prefix = p;
    budget = atoll(b);
  }
}

static int Targeted(int fd) {
  char link[64], path[4096];
  snprintf(link, sizeof(link), "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof(path) - 1);
  if (n <= 0) return 0;
  path[n] = '\0';
  return strncmp(path, prefix, strlen(prefix)) == 0;
}

/* 1 if a write of `count` bytes to `fd` must fail (the disk is full). */
static int DiskFull(int fd, size_t count) {
  if (prefix == NULL || count == 0 || !Targeted(fd)) return 0;
  if (used + (long long)count > budget) {
    used = budget; /* full from now on */
    return 1;
  }
  used += (long long)count;
  return 0;
}

typedef ssize_t (*WriteFn)(int, const void*, size_t);
typedef ssize_t (*PwriteFn)(int, const void*, size_t, off_t);
typedef ssize_t (*WritevFn)(int, const struct iovec*, int);

#define REAL(name, type)   \
  static type real = NULL; \
  if (real == NULL) real = (type)dlsym(RTLD_NEXT, name)

#define FAIL_IF_FULL(fd, count) \
  if (DiskFull(fd, count)) {    \
    errno = ENOSPC;             \
    return -1;                  \
  }

ssize_t write(int fd, const void* data, size_t count) {
  REAL("write", WriteFn);
  FAIL_IF_FULL(fd, count);
  return real(fd, data, count);
}

ssize_t pwrite(int fd, const void* data, size_t count, off_t offset) {
  REAL("pwrite", PwriteFn);
  FAIL_IF_FULL(fd, count);
  return real(fd, data, count, offset);
}

ssize_t pwrite64(int fd, const void* data, size_t count, off_t offset) {
  REAL("pwrite64", PwriteFn);
  FAIL_IF_FULL(fd, count);
  return real(fd, data, count, offset);
}

ssize_t writev(int fd, const struct iovec* iov, int n) {
  REAL("writev", WritevFn);
  size_t count = 0;
  for (int i = 0; i < n; ++i) count += iov[i].iov_len;
  FAIL_IF_FULL(fd, count);
  return real(fd, iov, n);
}
