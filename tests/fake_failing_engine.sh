#!/usr/bin/env bash
# Test double for the failure path: runs the real engine, except for a run whose scene
# velocity file marks it as doomed, which ends like a LIGGGHTS error (message in the log, exit 3).
set -u
real="${DUSTCAMPAIGN_REAL_ENGINE:?}"
if [ -f spec.json ] && grep -q '"velocity": 7.0' spec.json; then
  echo "ERROR: injected failure for the test (./src/fake.cpp:1)" >> log.liggghts
  exit 3
fi
exec "$real" "$@"
