# Shared helpers of the bench scripts (sourced).
machine_description() {
  local cpu cores mem
  cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
  cores=$(nproc)
  mem=$(awk '/MemTotal/ {printf "%.0f GiB", $2 / 1048576}' /proc/meminfo)
  echo "$cpu, $cores cores, $mem, $(uname -sr)"
}
json_number() {  # json_number KEY < json
  python3 -c "import json,sys; print(json.load(sys.stdin)['$1'])"
}
median() { sort -g | awk '{a[NR]=$1} END {if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
