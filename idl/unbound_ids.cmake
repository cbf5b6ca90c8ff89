# Writes a copy of footfall.idl whose `Id` typedef is an unbounded string, for fastddsgen
# (cmake -DIN=footfall.idl -DOUT=<build dir>/footfall.idl -P unbound_ids.cmake).
# fastddsgen 2.3.0 makes a bounded string a fixed_string, which cuts a longer string silently when a
# sample is read: a 65-byte id would arrive as another, valid 64-byte id. Unbounded, the services see
# the whole id and refuse it by name (services/ids.h). The encoding within the bound is the same.
file(READ "${IN}" text)
set(bounded "typedef string<MAX_ID_BYTES> Id;")
string(FIND "${text}" "${bounded}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${IN}: no '${bounded}' to unbind (idl/unbound_ids.cmake)")
endif()
string(REPLACE "${bounded}" "typedef string Id;  // bounded in idl/footfall.idl; see idl/unbound_ids.cmake" text "${text}")
file(WRITE "${OUT}" "${text}")
