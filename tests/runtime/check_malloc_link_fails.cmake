# ctest helper: a program that calls malloc must not link with the firmware's link setup (no
# _sbrk, no heap region), so that heap use is caught at build time.
#   cmake -DCXX=arm-none-eabi-g++ -DSOURCE=uses_malloc.cpp -DLINKER_SCRIPT=... -DOUT=... -P ...
execute_process(
  COMMAND ${CXX} -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2
          --specs=nano.specs -nostartfiles -T${LINKER_SCRIPT} ${SOURCE} -o ${OUT}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "a program using malloc linked: the heap is not locked out")
endif()
string(FIND "${err}" "_sbrk" at)
if(at EQUAL -1)
  message(FATAL_ERROR "link failed for another reason than the missing heap:\n${err}")
endif()
message(STATUS "malloc does not link (undefined _sbrk), as required")
