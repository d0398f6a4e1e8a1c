# ctest: the budget image's footprint. Reports (and requires):
#  - flash = .text + .ARM.exidx + .data's initial values <= FLASH_LIMIT;
#  - executor RAM = .data + .bss (incl. alignment) + the stack reserve <= RAM_LIMIT (the learner's
#    side, in its own region, is reported separately);
#  - no heap: none of newlib's allocator, sbrk, operator new or printf is linked into the budget
#    image (--gc-sections keeps only what is reachable), while the demo image does link malloc and
#    printf (the positive control: the check can see them when they are there);
#  - the worst static stack depth from main (GCC's -fcallgraph-info=su) fits the stack reserve.
#   -DSIZE -DNM -DPYTHON -DSTACK_SCRIPT -DBUDGET -DDEMO -DCALLGRAPH_DIR -DSTACK_RESERVE -DFLASH_LIMIT -DRAM_LIMIT
function(run out)
  execute_process(COMMAND ${ARGN} OUTPUT_VARIABLE text RESULT_VARIABLE code)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "failed (${code}): ${ARGN}")
  endif()
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

function(section_size text name out)
  string(REGEX MATCH "\n${name} +([0-9]+)" m "${text}")
  if(m)
    set(${out} ${CMAKE_MATCH_1} PARENT_SCOPE)
  else()
    set(${out} 0 PARENT_SCOPE)
  endif()
endfunction()

function(symbol_address text name out)
  string(REGEX MATCH "([0-9a-f]+) [A-Za-z] ${name}\n" m "${text}")
  if(NOT m)
    message(FATAL_ERROR "no symbol ${name} in the image")
  endif()
  math(EXPR value "0x${CMAKE_MATCH_1}")
  set(${out} ${value} PARENT_SCOPE)
endfunction()

run(sections ${SIZE} -A -d ${BUDGET})
run(berkeley ${SIZE} -B -d ${BUDGET} ${DEMO})
message(STATUS "arm-none-eabi-size (Berkeley; bss includes the learner's region):\n${berkeley}")
section_size("${sections}" "\\.text" text)
section_size("${sections}" "\\.ARM\\.exidx" exidx)
section_size("${sections}" "\\.data" data)
section_size("${sections}" "\\.bss" bss)
section_size("${sections}" "\\.learner" learner)
run(symbols ${NM} ${BUDGET})
symbol_address("${symbols}" "__bss_end" bss_end)
symbol_address("${symbols}" "__data_start" ram_start)
math(EXPR flash "${text} + ${exidx} + ${data}")
math(EXPR static_ram "${bss_end} - ${ram_start}")
math(EXPR ram "${static_ram} + ${STACK_RESERVE}")
message(STATUS "budget image: .text ${text}, .ARM.exidx ${exidx}, .data ${data}, .bss ${bss} bytes; "
               "learner's region ${learner} bytes")
message(STATUS "flash ${flash} of ${FLASH_LIMIT} bytes; executor RAM ${ram} of ${RAM_LIMIT} bytes "
               "(.data + .bss + alignment ${static_ram} + stack reserve ${STACK_RESERVE})")
if(flash GREATER FLASH_LIMIT OR ram GREATER RAM_LIMIT)
  message(FATAL_ERROR "the budget image exceeds its flash or RAM budget")
endif()

set(heap_and_printf malloc _malloc_r free _free_r calloc _calloc_r realloc _realloc_r _sbrk _sbrk_r
    _Znwj _Znaj _ZdlPv _ZdaPv printf _printf_r _vfprintf_r _dtoa_r)
foreach(symbol IN LISTS heap_and_printf)
  if("${symbols}" MATCHES " ${symbol}\n")
    message(FATAL_ERROR "the budget image links ${symbol}: something reachable allocates or prints")
  endif()
endforeach()
run(demo_symbols ${NM} ${DEMO})
foreach(symbol _malloc_r _vfprintf_r)
  if(NOT "${demo_symbols}" MATCHES " ${symbol}\n")
    message(FATAL_ERROR "the demo image has no ${symbol}: the heap check cannot tell presence from absence")
  endif()
endforeach()
message(STATUS "no heap: the budget image links none of ${heap_and_printf}; the demo image links _malloc_r and _vfprintf_r")

execute_process(COMMAND ${PYTHON} ${STACK_SCRIPT} ${CALLGRAPH_DIR} main OUTPUT_VARIABLE stack RESULT_VARIABLE code)
message(STATUS "${stack}")
string(REGEX MATCH "from main: ([0-9]+) bytes" m "${stack}")
if(NOT code EQUAL 0 OR NOT m)
  message(FATAL_ERROR "no static stack bound")
endif()
if(CMAKE_MATCH_1 GREATER STACK_RESERVE)
  message(FATAL_ERROR "the worst static stack depth ${CMAKE_MATCH_1} exceeds the reserve ${STACK_RESERVE}")
endif()
