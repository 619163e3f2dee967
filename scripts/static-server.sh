# Sourced by scripts/test.sh and scripts/bench-train-web.sh (not run): start_static_server DIR
# serves DIR on a free port of 127.0.0.1 in the background, sets $port and $server (its pid;
# the caller kills it, e.g. in its EXIT trap) and returns once it answers.
start_static_server() {
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1]); s.close()')
  (cd "$1" && exec python3 -m http.server "$port" --bind 127.0.0.1 > /dev/null 2>&1) &
  server=$!
  for _ in $(seq 50); do
    curl -sf "http://127.0.0.1:$port/" > /dev/null && return 0
    sleep 0.2
  done
  echo "the static server of $1 on port $port does not answer" >&2
  return 1
}
