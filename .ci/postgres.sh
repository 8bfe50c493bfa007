# Sourced by .ci/run: a PostgreSQL server for the program library's tests
# (tests/test_library.py). Installs the server when absent, starts a cluster, creates a
# role and database and exports OLP_TEST_POSTGRES_URL (a SQLAlchemy URL, psycopg 3).
# Runs as root; the server runs as the postgres user.
_olp_pg() {
  if ! ls /usr/lib/postgresql/*/bin/pg_ctl >/dev/null 2>&1; then
    apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q postgresql
  fi
  local ver clusters state port found
  ver=$(ls /usr/lib/postgresql | sort -V | tail -n 1)
  clusters=$(pg_lsclusters -h)
  found=$(awk -v v="$ver" '$1 == v && $2 == "main"' <<<"$clusters")
  if [ -z "$found" ]; then
    pg_createcluster "$ver" main >/dev/null
    found=$(pg_lsclusters -h | awk -v v="$ver" '$1 == v && $2 == "main"')
  fi
  state=$(awk '{print $4}' <<<"$found")
  port=$(awk '{print $3}' <<<"$found")
  if [ "$state" != "online" ]; then
    pg_ctlcluster "$ver" main start
  fi
  local role db
  role=$(su postgres -c "psql -p $port -tAc \"SELECT 1 FROM pg_roles WHERE rolname = 'olp_test'\"")
  if [ "$role" != "1" ]; then
    su postgres -c "psql -p $port -qc \"CREATE ROLE olp_test LOGIN PASSWORD 'olp_test'\""
  fi
  db=$(su postgres -c "psql -p $port -tAc \"SELECT 1 FROM pg_database WHERE datname = 'olp_test'\"")
  if [ "$db" != "1" ]; then
    su postgres -c "createdb -p $port -O olp_test olp_test"
  fi
  export OLP_TEST_POSTGRES_URL="postgresql+psycopg://olp_test:olp_test@127.0.0.1:$port/olp_test"
}
_olp_pg
unset -f _olp_pg
