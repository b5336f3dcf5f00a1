#!/bin/sh
# A modnav agent in POSIX shell: forward three times, then turn left, repeat; it never stops.
#   modnav eval --agent "exec:sh examples/agent.sh" --agent-frames none …
# The protocol (docs/agents.md): JSON lines on stdin, one answer line per observation on stdout.
n=0
while IFS= read -r line; do
  case "$line" in
    *'"type":"hello"'*) echo '{"type":"hello","protocol":"modnav-agent/1"}' ;;
    *'"type":"reset"'*) n=0 ;;
    *'"type":"observation"'*)
      n=$((n + 1))
      if [ $((n % 4)) -eq 0 ]; then echo '{"action":"turn_left"}'; else echo '{"action":"move_forward"}'; fi ;;
    *'"type":"bye"'*) exit 0 ;;
  esac
done
