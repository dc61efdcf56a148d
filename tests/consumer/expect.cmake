# SPDX-License-Identifier: GPL-3.0-or-later
# Runs PROGRAM; fails unless it exits with EXPECT_CODE and, when given,
# prints EXPECT_ERROR on stderr.
execute_process(COMMAND ${PROGRAM} RESULT_VARIABLE code ERROR_VARIABLE err)
if(NOT code STREQUAL EXPECT_CODE)
  message(FATAL_ERROR "${PROGRAM} exited with ${code}, expected ${EXPECT_CODE}; stderr: ${err}")
endif()
if(DEFINED EXPECT_ERROR)
  string(FIND "${err}" "${EXPECT_ERROR}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "stderr lacks '${EXPECT_ERROR}': ${err}")
  endif()
endif()
