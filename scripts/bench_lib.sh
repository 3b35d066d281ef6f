# Shared by the benchmark scripts (sourced): needs $work and $semap.
# synth NAME ARGS...: the `semap synth` sequence $work/NAME, generated once; prints its path.
synth() {
  local name=$1; shift
  [ -f "$work/$name/rgb.txt" ] || $semap synth "$work/$name" -q "$@" > /dev/null
  echo "$work/$name"
}
