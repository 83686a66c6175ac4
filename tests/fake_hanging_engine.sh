#!/usr/bin/env bash
# Test double for collision runs that never end (a walltime kill, a worker lost mid-run): with
# DUSTCAMPAIGN_TEST_HANG set, every collision run sleeps instead of running; with
# DUSTCAMPAIGN_TEST_HANG_ONCE=FILE, only the one that creates FILE does. Everything else (the version
# query, an aggregate's relaxation) is the real engine.
set -u
real="${DUSTCAMPAIGN_REAL_ENGINE:?}"
once="${DUSTCAMPAIGN_TEST_HANG_ONCE:-}"
case "$*" in
  *collision.lmp*)
    [ -n "${DUSTCAMPAIGN_TEST_HANG:-}" ] && exec sleep 600
    if [ -n "$once" ] && [ ! -e "$once" ]; then touch "$once"; exec sleep 600; fi ;;
esac
exec "$real" "$@"
