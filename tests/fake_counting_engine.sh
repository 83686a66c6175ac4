#!/usr/bin/env bash
# Test double that counts collision runs: it appends the run id of each collision it starts (its
# working directory is the scratch directory .tmp-<run-id>-<host>-<pid>, holding spec.json) to
# $DUSTCAMPAIGN_ENGINE_LOG, then runs the real engine.
set -u
real="${DUSTCAMPAIGN_REAL_ENGINE:?}"
if [ -f spec.json ]; then
  dir=$(basename "$PWD")
  dir=${dir#.tmp-}
  echo "${dir%%-*}" >> "${DUSTCAMPAIGN_ENGINE_LOG:?}"
fi
exec "$real" "$@"
