#!/usr/bin/env bash
# A throwaway PostgreSQL server for the tests of `hdm batch` (its PostgreSQL result store).
#
# Usage:
#   scripts/services/postgres.sh start DIR [PORT]   start a server whose files all live in DIR
#   scripts/services/postgres.sh stop DIR           stop it (fine if it is not running)
#
# start: creates DIR if needed, runs initdb on DIR/pgdata (trust auth, test only), starts the server
# listening on 127.0.0.1:PORT only (PORT: a free one when not given) with its unix socket in
# DIR/pgsock, waits until pg_isready says ready, creates the database `hdm`, and prints exactly one
# line on stdout, the connection URL (also written to DIR/url):
#   postgresql://postgres@127.0.0.1:PORT/hdm
# Running start again on a DIR whose server is up just prints its URL again. The server log is
# DIR/postgres.log. On failure start prints why (and the log's tail) on stderr and exits 1.
#
# It never touches the system-wide cluster that Debian's postgresql package may have set up: its
# own data directory, port, socket and pid file. PostgreSQL refuses to run as root, so as root the
# server runs as the `postgres` system user (the package creates it); DIR must then be reachable
# by that user: DIR itself is made traversable for it, its parents must already be (/tmp is).
# Needs the Debian packages postgresql (15) and postgresql-client (scripts/install-deps.sh).
set -euo pipefail

prog="postgres.sh"
die() { echo "$prog: error: $*" >&2; exit 1; }
usage() { echo "usage: $0 start DIR [PORT] | stop DIR" >&2; exit 2; }

[ $# -ge 2 ] || usage
cmd="$1"
dir="$2"
port_arg="${3:-}"
[ -n "$dir" ] || usage
case "$cmd" in start) [ $# -le 3 ] || usage ;; stop) [ $# -eq 2 ] || usage ;; *) usage ;; esac

# The server binaries: /usr/lib/postgresql/<version>/bin, the newest version installed.
find_bindir() {
  local d best="" bestv=0 v
  for d in /usr/lib/postgresql/*/bin; do
    [ -x "$d/initdb" ] && [ -x "$d/pg_ctl" ] || continue
    v="$(basename "$(dirname "$d")")"
    [[ "$v" =~ ^[0-9]+$ ]] || continue
    if [ "$v" -gt "$bestv" ]; then bestv="$v"; best="$d"; fi
  done
  [ -n "$best" ] || die "no PostgreSQL server found in /usr/lib/postgresql/*/bin (install the Debian package postgresql: scripts/install-deps.sh)"
  echo "$best"
}

# Runs a command as the server's user: `postgres` when we are root, else ourselves. From / so that
# a working directory the postgres user cannot read gives no warnings.
if [ "$(id -u)" -eq 0 ]; then
  id -u postgres >/dev/null 2>&1 || die "no 'postgres' system user (it comes with the Debian package postgresql: scripts/install-deps.sh)"
  pguser=postgres
  as_pg() { (cd / && runuser -u postgres -- "$@"); }
else
  pguser="$(id -un)"
  as_pg() { (cd / && "$@"); }
fi

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()'
}

port_in_use() {  # true when something listens on 127.0.0.1:$1 (or on all addresses)
  python3 - "$1" <<'EOF'
import socket, sys
s = socket.socket()
try:
    s.bind(("127.0.0.1", int(sys.argv[1])))
except OSError:
    sys.exit(0)
sys.exit(1)
EOF
}

# The server of DIR is running when pg_ctl status says so.
running() {
  [ -f "$pgdata/PG_VERSION" ] || return 1
  as_pg "$bindir/pg_ctl" status -D "$pgdata" >/dev/null 2>&1
}

log_tail() {
  if [ -f "$log" ]; then
    echo "$prog: last lines of $log:" >&2
    tail -n 30 "$log" | sed 's/^/  | /' >&2
  else
    echo "$prog: no server log at $log" >&2
  fi
}

bindir="$(find_bindir)"
if [ "$cmd" = start ]; then
  mkdir -p "$dir" || die "cannot create $dir"
elif [ ! -d "$dir" ]; then
  echo "$prog: no folder $dir, so no server running there" >&2
  exit 0
fi
dir="$(cd "$dir" && pwd -P)"
pgdata="$dir/pgdata"
sockdir="$dir/pgsock"
log="$dir/postgres.log"

stop_server() {
  if ! running; then
    echo "$prog: no server running in $dir" >&2
    return 0
  fi
  if ! as_pg "$bindir/pg_ctl" stop -D "$pgdata" -m fast -w -t 30 >/dev/null; then
    echo "$prog: fast shutdown did not finish in 30 s, trying immediate" >&2
    as_pg "$bindir/pg_ctl" stop -D "$pgdata" -m immediate -w -t 30 >/dev/null || true
  fi
  if running; then
    die "could not stop the server in $dir"
  fi
  echo "$prog: stopped the server in $dir" >&2
}

start_server() {
  command -v python3 >/dev/null || die "python3 is needed to pick a free port"

  # The server's user must reach DIR: make DIR itself traversable for it; its parents must be.
  if [ "$pguser" = postgres ] && ! runuser -u postgres -- test -x "$dir"; then
    chmod o+x "$dir"
    runuser -u postgres -- test -x "$dir" ||
      die "the postgres user cannot reach $dir (a parent folder is not traversable for it); use a DIR under /tmp"
  fi

  # Unix socket paths are limited to 107 bytes: DIR/pgsock/.s.PGSQL.NNNNN must fit.
  [ ${#sockdir} -le 90 ] || die "DIR is too long for a unix socket path (${#sockdir} > 90 characters): $dir"

  if running; then
    [ -s "$dir/url" ] || die "a server runs in $dir but $dir/url is missing; stop it first ($0 stop $dir)"
    echo "$prog: the server in $dir is already running" >&2
    cat "$dir/url"
    return 0
  fi

  if [ ! -f "$pgdata/PG_VERSION" ]; then
    if [ -e "$pgdata" ] && [ -n "$(ls -A "$pgdata" 2>/dev/null)" ]; then
      die "$pgdata exists but holds no PostgreSQL cluster; remove it or use another DIR"
    fi
    mkdir -p "$pgdata"
    chown "$pguser" "$pgdata"
    chmod 0700 "$pgdata"
    if ! as_pg "$bindir/initdb" -D "$pgdata" -U postgres --auth=trust --encoding=UTF8 --locale=C \
        --no-sync >"$dir/initdb.log" 2>&1; then
      sed 's/^/  | /' "$dir/initdb.log" >&2
      die "initdb failed on $pgdata (its output above, also in $dir/initdb.log)"
    fi
    # Test-only settings: loopback only, no durability, no dependence on /dev/shm's size.
    as_pg tee -a "$pgdata/postgresql.conf" >/dev/null <<EOF

# --- scripts/services/postgres.sh (a throwaway test server) ---
listen_addresses = '127.0.0.1'
unix_socket_directories = '$sockdir'
fsync = off
synchronous_commit = off
full_page_writes = off
dynamic_shared_memory_type = mmap
max_connections = 100
logging_collector = off
log_min_messages = warning
EOF
  fi

  mkdir -p "$sockdir"
  chown "$pguser" "$sockdir"
  chmod 0700 "$sockdir"
  touch "$log"
  chown "$pguser" "$log"

  # Port: the one asked for, else a free one; a picked port taken meanwhile by someone else is
  # retried with another one.
  local port tries=0 max_tries=1
  [ -z "$port_arg" ] && max_tries=5
  if [ -n "$port_arg" ]; then
    [[ "$port_arg" =~ ^[0-9]+$ ]] && [ "$port_arg" -ge 1 ] && [ "$port_arg" -le 65535 ] || die "bad PORT: $port_arg"
    port_in_use "$port_arg" && die "port $port_arg on 127.0.0.1 is already in use"
  fi
  while :; do
    tries=$((tries + 1))
    port="${port_arg:-$(free_port)}"
    echo "--- scripts/services/postgres.sh: starting on 127.0.0.1:$port ($(date -Is)) ---" >>"$log"
    local log_at
    log_at="$(stat -c %s "$log")"
    # pg_ctl -w waits for the server itself; the server's output goes to the log, never to our
    # stdout/stderr (a test harness waits on those pipes).
    if as_pg "$bindir/pg_ctl" start -D "$pgdata" -l "$log" -w -t 30 -o "-p $port" \
        </dev/null >>"$log" 2>&1; then
      break
    fi
    if [ "$tries" -lt "$max_tries" ] && tail -c +"$((log_at + 1))" "$log" | grep -q "could not bind\|Address already in use"; then
      echo "$prog: port $port was taken meanwhile, trying another one" >&2
      continue
    fi
    log_tail
    die "the server in $dir did not start (pg_ctl start failed)"
  done

  local ready=""
  for _ in $(seq 1 60); do
    if pg_isready -q -h 127.0.0.1 -p "$port" -d postgres -U postgres -t 2; then ready=1; break; fi
    sleep 0.5
  done
  if [ -z "$ready" ]; then
    log_tail
    as_pg "$bindir/pg_ctl" stop -D "$pgdata" -m immediate >/dev/null 2>&1 || true
    die "the server in $dir is not ready on 127.0.0.1:$port after 30 s (pg_isready)"
  fi

  local psql=(psql -X -q -v ON_ERROR_STOP=1 -h 127.0.0.1 -p "$port" -U postgres)
  if [ "$("${psql[@]}" -d postgres -tAc "select 1 from pg_database where datname = 'hdm'")" != 1 ]; then
    "${psql[@]}" -d postgres -c "create database hdm" >/dev/null ||
      { log_tail; die "could not create the database hdm"; }
  fi
  local url="postgresql://postgres@127.0.0.1:$port/hdm"
  [ "$(psql -X -tA "$url" -c 'select 1' 2>&1)" = 1 ] ||
    { log_tail; die "the server runs but 'select 1' over $url fails"; }
  echo "$url" >"$dir/url"
  echo "$port" >"$dir/port"
  echo "$prog: PostgreSQL $("$bindir/postgres" -V | awk '{print $3}') ready in $dir" >&2
  echo "$url"
}

case "$cmd" in
  start) start_server ;;
  stop) stop_server ;;
esac
