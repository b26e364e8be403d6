# sil/progress.sh — progress of a long run for the person at the terminal (bash, sourced by
# sil/run, tests/robustness/robustness.sh and tests/bench/bench.sh).
#
#   progress_init      PROGRESS_MODE from STRIDE_PROGRESS: tty (one line rewritten in place with
#                      "\r"), lines (a plain line every STRIDE_PROGRESS_EVERY wall seconds, default
#                      5: for a log), off, or auto (the default: tty when the progress stream is a
#                      terminal, else lines). The stream is file descriptor STRIDE_PROGRESS_FD
#                      (default 2, stderr). Returns 1 with a reason on stderr for a bad value
#                      (nothing is set then).
#   progress_show TEXT tty: TEXT replaces the line; lines: TEXT is printed when the interval has
#                      passed since the last line (the first that long after progress_init, so a
#                      short run prints none); off: nothing.
#   progress_break     before other output on the same terminal: ends the in-place line.
#   progress_end       the last TEXT when a line was printed before and this one was not; ends
#                      the in-place line.
#   progress_clear     tty: wipes the in-place line (for a report that should not stay on screen).
#   progress_run TEXT CMD...  runs CMD in the background (stdin /dev/null) and shows "TEXT, N s"
#                      while it runs, then clears the line; returns CMD's exit status. The
#                      caller's redirections of the call apply to CMD and to the reports: point
#                      STRIDE_PROGRESS_FD at a descriptor of its own (e.g. exec 3>&2) first.
#   progress_filter    stdin to stderr line by line, the "walksim: progress ..." lines (walksim
#                      --progress lines) through progress_show, the others as they are (after
#                      progress_break when the progress stream is stderr); progress_end at EOF.
# Cost: a few builtins per report; progress_run polls twice a second (a sleep each).

progress_init() {
  local mode=${STRIDE_PROGRESS:-auto} fd=${STRIDE_PROGRESS_FD:-2} every=${STRIDE_PROGRESS_EVERY:-5}
  case "$mode" in
    auto|tty|lines|off) ;;
    *) echo "progress: STRIDE_PROGRESS wants auto, tty, lines or off, not '$mode'" >&2; return 1 ;;
  esac
  if ! [[ "$fd" =~ ^[0-9]$ ]] || ! { true >&"$fd"; } 2>/dev/null; then
    echo "progress: STRIDE_PROGRESS_FD wants an open file descriptor 0..9, not '$fd'" >&2; return 1
  fi
  if ! [[ "$every" =~ ^[1-9][0-9]*$ ]]; then
    echo "progress: STRIDE_PROGRESS_EVERY wants whole seconds >= 1, not '$every'" >&2; return 1
  fi
  if [ "$mode" = auto ]; then
    if [ -t "$fd" ]; then mode=tty; else mode=lines; fi
  fi
  PROGRESS_MODE=$mode PROGRESS_FD=$fd PROGRESS_EVERY_S=$every
  PROGRESS_NEXT=$((SECONDS + every)) PROGRESS_OPEN=0 PROGRESS_PRINTED=0 PROGRESS_PENDING=""
  return 0
}

progress_show() {
  case "${PROGRESS_MODE:-off}" in
    tty) printf '\r%s\033[K' "$1" >&"$PROGRESS_FD"; PROGRESS_OPEN=1 ;;
    lines)
      if [ "$SECONDS" -ge "$PROGRESS_NEXT" ]; then
        printf '%s\n' "$1" >&"$PROGRESS_FD"
        PROGRESS_NEXT=$((SECONDS + PROGRESS_EVERY_S)) PROGRESS_PRINTED=1 PROGRESS_PENDING=""
      else
        PROGRESS_PENDING=$1
      fi ;;
  esac
  return 0
}

progress_break() {
  if [ "${PROGRESS_OPEN:-0}" = 1 ]; then printf '\n' >&"$PROGRESS_FD"; PROGRESS_OPEN=0; fi
  return 0
}

progress_end() {
  if [ "${PROGRESS_MODE:-off}" = lines ] && [ "${PROGRESS_PRINTED:-0}" = 1 ] && [ -n "$PROGRESS_PENDING" ]; then
    printf '%s\n' "$PROGRESS_PENDING" >&"$PROGRESS_FD"
  fi
  PROGRESS_PENDING=""
  progress_break
}

progress_clear() {
  if [ "${PROGRESS_OPEN:-0}" = 1 ]; then printf '\r\033[K' >&"$PROGRESS_FD"; PROGRESS_OPEN=0; fi
  PROGRESS_PENDING=""
  return 0
}

progress_run() {
  local text=$1 t0=$SECONDS pid rc
  shift
  "$@" &
  pid=$!
  while kill -0 "$pid" 2>/dev/null; do
    progress_show "$text, $((SECONDS - t0)) s"
    sleep 0.5
  done
  wait "$pid"; rc=$?
  progress_clear
  return "$rc"
}

progress_filter() {
  local line
  while IFS= read -r line || [ -n "$line" ]; do
    case "$line" in
      "walksim: progress "*) progress_show "$line" ;;
      *) [ "${PROGRESS_FD:-2}" = 2 ] && progress_break
         printf '%s\n' "$line" >&2 ;;
    esac
  done
  progress_end
}
