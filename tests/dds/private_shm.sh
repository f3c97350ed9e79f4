#!/bin/sh
# Runs a test that kills processes in its own mount namespace with a private /dev/shm, so that
# the files its killed nodes leave never reach other tests running at the same time, and lists
# what was left when it ends (the namespace and its tmpfs vanish with it).
# Usage: private_shm.sh COMMAND [ARGS...]. Without permission for unshare it runs COMMAND as is.
if [ -z "$FJR_PRIVATE_SHM" ] && unshare --mount true 2>/dev/null; then
  FJR_PRIVATE_SHM=1 exec unshare --mount -- sh -c \
    'mount --make-rprivate / && mount -t tmpfs -o size=512m tmpfs /dev/shm && exec "$0" "$@"' "$0" "$@"
fi
if [ -n "$FJR_PRIVATE_SHM" ]; then
  "$@"
  rc=$?
  n=$(ls /dev/shm | wc -l)
  echo "private /dev/shm: $n file(s) left by killed processes at the end (discarded with the namespace)" >&2
  exit $rc
fi
echo "private_shm.sh: unshare not permitted; running in the shared /dev/shm" >&2
exec "$@"
