# cmake -DFILE=path "-DTEXTS=text;text;..." -P check_file.cmake: fails unless the file exists and holds every
# text (plain substrings).
if(NOT EXISTS "${FILE}")
  message(FATAL_ERROR "missing: ${FILE}")
endif()
file(READ "${FILE}" content)
foreach(t IN LISTS TEXTS)
  string(FIND "${content}" "${t}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${FILE}: does not hold '${t}'")
  endif()
endforeach()
