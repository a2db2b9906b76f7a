#!/bin/sh
# Container entrypoint: applies the kernel's netem to eth0 when NETEM is set, then runs the given command.
#   NETEM="delay 50ms 5ms loss 1%"  tc-netem arguments (the same syntax as the executables' --netem); netem
#                                   shapes EGRESS, so a container's NETEM delays what it sends
#   NETEM_DEV=eth0                  the interface (the container's side of the compose bridge)
#   MMT_DRY_RUN=1                   print the commands instead of running them (used by the tests)
set -eu
set -f  # NETEM is split into words on purpose (one tc argument each), but must never be glob-expanded

dev="${NETEM_DEV:-eth0}"
run() {
  if [ "${MMT_DRY_RUN:-0}" = 1 ]; then
    printf '%s\n' "$*"
  else
    "$@"
  fi
}

if [ -n "${NETEM:-}" ]; then
  case " $NETEM " in
    *" outage "*|*" seed "*)
      echo "entrypoint: NETEM='$NETEM': 'outage' and 'seed' are the in-process emulator's (--netem), not tc's; leave them out here" >&2
      exit 2 ;;
  esac
  # shellcheck disable=SC2086
  run tc qdisc add dev "$dev" root netem $NETEM
fi
if [ "$#" -eq 0 ]; then
  echo "entrypoint: no command given (e.g. mmt-master --duration 30)" >&2
  exit 2
fi
if [ "${MMT_DRY_RUN:-0}" = 1 ]; then
  printf 'exec %s\n' "$*"
  exit 0
fi
exec "$@"
