#!/usr/bin/env bash
# Test double for collision runs that never end (a walltime kill, a worker lost mid-run): with
# DUSTCAMPAIGN_TEST_HANG set, a collision deck sleeps instead of running; everything else (the
# version query, an aggregate's relaxation) is the real engine.
set -u
real="${DUSTCAMPAIGN_REAL_ENGINE:?}"
if [ -n "${DUSTCAMPAIGN_TEST_HANG:-}" ]; then
  case "$*" in *collision.lmp*) exec sleep 600 ;; esac
fi
exec "$real" "$@"
