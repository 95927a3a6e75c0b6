# rcal: the only entry point. Everything is built into build/.
#
#   make                build the firmware library, the host tools and every test
#   make test           every check CI runs (unit tests, sanitizers, ARM build and
#                       symbol checks, static analysis); what .ci/run calls
#   make bench          benchmarks: print figures, never fail on time
#   make firmware-arm   the Cortex-M4F (float) and Cortex-M7 (double) libraries
#   make install PREFIX=/usr/local
#   make clean
#
# Sources are found by wildcard, so a new firmware/src/*.c, host/src/*.cpp or
# tests/*/test_*.c[pp] needs no edit here.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := all
.SUFFIXES:
.DELETE_ON_ERROR:
# Keep intermediate objects (support objects are built by pattern rules).
.SECONDARY:
MAKEFLAGS += --no-builtin-rules
# Build with every core unless the caller chose -j.
ifeq ($(filter -j%,$(MAKEFLAGS)),)
MAKEFLAGS += -j$(shell nproc 2>/dev/null || echo 2)
endif

B := build
PREFIX ?= /usr/local
# V=1 shows every command; by default a short line per step.
ifeq ($(V),1)
say :=
else
say = @printf '  %-6s %s\n' $(1) $(2);
endif

# --- dependencies: install the Debian packages when a check fails ------------
ifeq ($(filter clean,$(MAKECMDGOALS)),)
DEPS_STATUS := $(shell tools/check-deps >/dev/null 2>&1 || tools/bootstrap >&2; \
                       tools/check-deps >/dev/null 2>&1 && echo ok)
ifneq ($(DEPS_STATUS),ok)
$(error rcal: dependencies still missing after tools/bootstrap: $(shell tools/check-deps))
endif
endif

CC := gcc
CXX := g++
ARM_CC := arm-none-eabi-gcc
ARM_AR := arm-none-eabi-ar
ARM_SIZE := arm-none-eabi-size

# --- firmware (C99) ------------------------------------------------------------
FW_SRCS := $(wildcard firmware/src/*.c)
FW_WARN := -std=c99 -pedantic-errors -Wall -Wextra -Werror \
  -Wconversion -Wsign-conversion -Wdouble-promotion -Wfloat-equal -Wshadow -Wundef \
  -Wcast-qual -Wcast-align -Wstrict-prototypes -Wmissing-prototypes -Wmissing-declarations \
  -Wswitch-enum -Wvla -Wwrite-strings -Wpointer-arith -Wold-style-definition \
  -fno-common -ffunction-sections -fdata-sections -ffp-contract=off
FW_STACK := -fstack-usage -fcallgraph-info=su -Wstack-usage=2048
FW_INC := -Ifirmware/include

SAN := -g -O1 -fsanitize=address,undefined,float-divide-by-zero,float-cast-overflow \
  -fno-sanitize-recover=all -fno-omit-frame-pointer
ARM_M4F := -mthumb -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -DRCAL_SINGLE_PRECISION=1
ARM_M7 := -mthumb -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard

# Variants of the firmware library: name, compiler, archiver, flags.
FW_VARIANTS := host-double host-float test-double test-float san-double san-float cortex-m4f cortex-m7
FWV_CC_host-double := $(CC)
FWV_CC_host-float := $(CC)
FWV_CC_test-double := $(CC)
FWV_CC_test-float := $(CC)
FWV_CC_san-double := $(CC)
FWV_CC_san-float := $(CC)
FWV_CC_cortex-m4f := $(ARM_CC)
FWV_CC_cortex-m7 := $(ARM_CC)
FWV_FLAGS_host-double := -O2 -g -DNDEBUG $(FW_STACK)
FWV_FLAGS_host-float := -O2 -g -DNDEBUG -DRCAL_SINGLE_PRECISION=1 $(FW_STACK)
FWV_FLAGS_test-double := -O2 -g
FWV_FLAGS_test-float := -O2 -g -DRCAL_SINGLE_PRECISION=1
FWV_FLAGS_san-double := $(SAN)
FWV_FLAGS_san-float := $(SAN) -DRCAL_SINGLE_PRECISION=1
FWV_FLAGS_cortex-m4f := -O2 -DNDEBUG $(ARM_M4F) $(FW_STACK)
FWV_FLAGS_cortex-m7 := -O2 -DNDEBUG $(ARM_M7) $(FW_STACK)
FWV_AR_cortex-m4f := $(ARM_AR)
FWV_AR_cortex-m7 := $(ARM_AR)

define fw_lib
FW_OBJS_$(1) := $$(patsubst firmware/src/%.c,$(B)/firmware/$(1)/obj/%.o,$(FW_SRCS))
$(B)/firmware/$(1)/obj/%.o: firmware/src/%.c
	@mkdir -p $$(@D)
	$$(call say,CC,$$@)$$(FWV_CC_$(1)) $$(FWV_FLAGS_$(1)) $$(FW_WARN) $$(FW_INC) -MMD -MP -c $$< -o $$@
$(B)/firmware/$(1)/librcal.a: $$(FW_OBJS_$(1))
	@rm -f $$@
	$$(call say,AR,$$@)$$(or $$(FWV_AR_$(1)),ar) rcs $$@ $$^
-include $$(FW_OBJS_$(1):.o=.d)
endef
$(foreach v,$(FW_VARIANTS),$(eval $(call fw_lib,$(v))))

# --- firmware tests: one executable per tests/firmware/test_*.c and variant ------
SUP_SRCS := $(wildcard tests/support/*.c)
FW_TEST_SRCS := $(wildcard tests/firmware/test_*.c)
TEST_CFLAGS := -std=c99 -Wall -Wextra -Werror -Wshadow -Wno-missing-field-initializers -ffp-contract=off
TEST_INC := -Itests/support -Ifirmware/include -Ifirmware/src
ALLOC_WRAP := -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free

# $(1): firmware variant the tests link (test-* or san-*)
define fw_tests
SUP_OBJS_$(1) := $$(patsubst tests/support/%.c,$(B)/tests/$(1)/support/%.o,$(SUP_SRCS))
$(B)/tests/$(1)/support/%.o: tests/support/%.c
	@mkdir -p $$(@D)
	$$(call say,CC,$$@)$(CC) $$(FWV_FLAGS_$(1)) $$(TEST_CFLAGS) $$(TEST_INC) -MMD -MP -c $$< -o $$@
$(B)/tests/$(1)/firmware/%: tests/firmware/%.c $$(SUP_OBJS_$(1)) $(B)/firmware/$(1)/librcal.a
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CC) $$(FWV_FLAGS_$(1)) $$(TEST_CFLAGS) $$(TEST_INC) -MMD -MP $$< $$(SUP_OBJS_$(1)) \
	  $(B)/firmware/$(1)/librcal.a -lcmocka -lm -lpthread $(ALLOC_WRAP) -o $$@
FW_TESTS_$(1) := $$(patsubst tests/firmware/%.c,$(B)/tests/$(1)/firmware/%,$(FW_TEST_SRCS))
-include $$(SUP_OBJS_$(1):.o=.d) $$(addsuffix .d,$$(FW_TESTS_$(1)))
endef
$(foreach v,test-double test-float san-double san-float,$(eval $(call fw_tests,$(v))))

# --- host (C++17): library of host/src, one program per host/app/<name>/ ----------
HOST_SRCS := $(wildcard host/src/*.cpp)
HOST_APPS := $(notdir $(wildcard host/app/*))
HOST_TEST_SRCS := $(wildcard tests/host/test_*.cpp)
HOST_WARN := -std=c++17 -Wall -Wextra -Wpedantic -Werror -Wshadow -Wconversion -Wsign-conversion \
  -Wnon-virtual-dtor -Woverloaded-virtual -Wold-style-cast
SYS_INC := -isystem /usr/include/eigen3 -isystem /usr/include/coin -isystem /usr/include/suitesparse \
  $(patsubst -I%,-isystem %,$(shell pkg-config --cflags-only-I lcm glib-2.0 2>/dev/null))
HOST_INC := -Ihost/src -Ifirmware/include -I$(B)/gen $(SYS_INC) -DHAVE_CSTDDEF
HOST_LIBS := -lipopt -lspqr -lcholmod -lsuitesparseconfig -lyaml-cpp -lnlopt \
  $(shell pkg-config --libs lcm 2>/dev/null) -lpthread -lm

HOSTV_FLAGS_rel := -O2 -g -pthread
HOSTV_FLAGS_san := $(SAN) -pthread
HOSTV_FW_rel := test-double
HOSTV_FW_san := san-double

# $(1): host variant (rel or san)
define host_build
HOST_OBJS_$(1) := $$(patsubst host/src/%.cpp,$(B)/host/$(1)/obj/%.o,$(HOST_SRCS))
$(B)/host/$(1)/obj/%.o: host/src/%.cpp | gen
	@mkdir -p $$(@D)
	$$(call say,CXX,$$@)$(CXX) $$(HOSTV_FLAGS_$(1)) $$(HOST_WARN) $$(HOST_INC) -MMD -MP -c $$< -o $$@
$(B)/host/$(1)/librcalhost.a: $$(HOST_OBJS_$(1))
	@rm -f $$@
	$$(call say,AR,$$@)ar rcs $$@ $$^
$(B)/tests/host-$(1)/host/%: tests/host/%.cpp $(B)/host/$(1)/librcalhost.a \
    $(B)/firmware/$$(HOSTV_FW_$(1))/librcal.a $$(SUP_OBJS_$$(HOSTV_FW_$(1))) | gen
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CXX) $$(HOSTV_FLAGS_$(1)) $$(HOST_WARN) $$(HOST_INC) -Itests/support -MMD -MP $$< \
	  $$(SUP_OBJS_$$(HOSTV_FW_$(1))) $(B)/host/$(1)/librcalhost.a $(B)/firmware/$$(HOSTV_FW_$(1))/librcal.a \
	  $$(HOST_LIBS) -lcmocka -o $$@
HOST_TESTS_$(1) := $$(patsubst tests/host/%.cpp,$(B)/tests/host-$(1)/host/%,$(HOST_TEST_SRCS))
-include $$(HOST_OBJS_$(1):.o=.d) $$(addsuffix .d,$$(HOST_TESTS_$(1)))
endef
$(foreach v,rel san,$(eval $(call host_build,$(v))))

# $(1): program name (host/app/$(1)/*.cpp -> build/bin/$(1))
define host_app
APP_OBJS_$(1) := $$(patsubst host/app/$(1)/%.cpp,$(B)/app/$(1)/%.o,$$(wildcard host/app/$(1)/*.cpp))
$(B)/app/$(1)/%.o: host/app/$(1)/%.cpp | gen
	@mkdir -p $$(@D)
	$$(call say,CXX,$$@)$(CXX) $$(HOSTV_FLAGS_rel) $$(HOST_WARN) $$(HOST_INC) -MMD -MP -c $$< -o $$@
$(B)/bin/$(1): $$(APP_OBJS_$(1)) $(B)/host/rel/librcalhost.a $(B)/firmware/host-double/librcal.a
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CXX) $$(HOSTV_FLAGS_rel) $$(APP_OBJS_$(1)) $(B)/host/rel/librcalhost.a \
	  $(B)/firmware/host-double/librcal.a $$(HOST_LIBS) -o $$@
-include $$(APP_OBJS_$(1):.o=.d)
endef
$(foreach a,$(HOST_APPS),$(eval $(call host_app,$(a))))
BINS := $(addprefix $(B)/bin/,$(HOST_APPS))

# Generated code (LCM) lands in build/gen; nothing generated is committed.
.PHONY: gen
gen:
	@mkdir -p $(B)/gen

# --- benchmarks -----------------------------------------------------------------
BENCH_C_SRCS := $(wildcard tests/bench/bench_*.c)
# $(1): firmware variant (host-double or host-float)
define bench_c
$(B)/bench/$(1)/%: tests/bench/%.c $(B)/firmware/$(1)/librcal.a
	@mkdir -p $$(@D)
	$$(call say,LD,$$@)$(CC) $$(FWV_FLAGS_$(1)) -std=c99 -Wall -Wextra -Werror -Ifirmware/include -Ifirmware/src -Itests/support \
	  $$< tests/support/rcal_test_models.c $(B)/firmware/$(1)/librcal.a -lm -o $$@
BENCH_$(1) := $$(patsubst tests/bench/%.c,$(B)/bench/$(1)/%,$(BENCH_C_SRCS))
endef
$(foreach v,host-double host-float,$(eval $(call bench_c,$(v))))

# --- top-level targets ----------------------------------------------------------
ALL_FW_TESTS := $(FW_TESTS_test-double) $(FW_TESTS_test-float)
SAN_FW_TESTS := $(FW_TESTS_san-double) $(FW_TESTS_san-float)
ALL_HOST_TESTS := $(HOST_TESTS_rel)
SAN_HOST_TESTS := $(HOST_TESTS_san)

.PHONY: all firmware host tests unit sanitize lint cross firmware-arm symbols test bench install clean
all: firmware host tests
firmware: $(B)/firmware/host-double/librcal.a $(B)/firmware/host-float/librcal.a
host: $(BINS)
tests: $(ALL_FW_TESTS) $(ALL_HOST_TESTS)

define RUN_UNIT
	@tools/run-tests unit $(ALL_FW_TESTS) $(ALL_HOST_TESTS)
endef
define RUN_SANITIZE
	@ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  tools/run-tests sanitize $(SAN_FW_TESTS) $(SAN_HOST_TESTS)
endef
define RUN_LINT
	@echo "lint: cppcheck firmware/ tests/"
	@cppcheck --quiet --enable=warning,style,performance,portability --error-exitcode=2 --inline-suppr \
	  --std=c99 --suppress=missingIncludeSystem -DRCAL_SINGLE_PRECISION=0 -DRCAL_MAX_JOINTS=8 \
	  -Ifirmware/include -Ifirmware/src -Itests/support firmware/src tests/firmware tests/support
	@echo "lint: ok"
endef
define RUN_ARM
	@$(ARM_SIZE) -t $(B)/firmware/cortex-m4f/librcal.a $(B)/firmware/cortex-m7/librcal.a
	@tools/check-symbols --nm arm-none-eabi-nm --single-precision $(B)/firmware/cortex-m4f/librcal.a
	@tools/check-symbols --nm arm-none-eabi-nm $(B)/firmware/cortex-m7/librcal.a
endef
define RUN_SYMBOLS
	@tools/check-symbols --nm nm $(B)/firmware/host-double/librcal.a
	@tools/check-symbols --nm nm $(B)/firmware/host-float/librcal.a
	@if tools/check-symbols --nm nm $(B)/symbols/probe-host.a 2>/dev/null || \
	    tools/check-symbols --nm arm-none-eabi-nm --single-precision $(B)/symbols/probe-m4f.a 2>/dev/null; then \
	  echo "symbols: the checker accepted a forbidden probe object"; exit 1; \
	else echo "check-symbols: rejects the forbidden probe objects, as it must"; fi
endef

# Objects the symbol checker must reject (tests/symbols/).
$(B)/symbols/probe-host.a: tests/symbols/probe_forbidden.c
	@mkdir -p $(@D)
	$(call say,CC,$@)$(CC) -O2 -c $< -o $(B)/symbols/probe-host.o && ar rcs $@ $(B)/symbols/probe-host.o
$(B)/symbols/probe-m4f.a: tests/symbols/probe_forbidden.c
	@mkdir -p $(@D)
	$(call say,CC,$@)$(ARM_CC) -O2 $(ARM_M4F) -c $< -o $(B)/symbols/probe-m4f.o && $(ARM_AR) rcs $@ $(B)/symbols/probe-m4f.o
SYMBOL_PROBES := $(B)/symbols/probe-host.a $(B)/symbols/probe-m4f.a

unit: $(ALL_FW_TESTS) $(ALL_HOST_TESTS) $(BINS)
	$(RUN_UNIT)
sanitize: $(SAN_FW_TESTS) $(SAN_HOST_TESTS)
	$(RUN_SANITIZE)
lint:
	$(RUN_LINT)
firmware-arm cross: $(B)/firmware/cortex-m4f/librcal.a $(B)/firmware/cortex-m7/librcal.a
	$(RUN_ARM)
symbols: $(B)/firmware/host-double/librcal.a $(B)/firmware/host-float/librcal.a $(SYMBOL_PROBES)
	$(RUN_SYMBOLS)

# Build everything in parallel first, then run the checks one after the other so
# their reports do not interleave.
TEST_BUILD := $(ALL_FW_TESTS) $(ALL_HOST_TESTS) $(SAN_FW_TESTS) $(SAN_HOST_TESTS) $(BINS) \
  $(B)/firmware/cortex-m4f/librcal.a $(B)/firmware/cortex-m7/librcal.a \
  $(B)/firmware/host-double/librcal.a $(B)/firmware/host-float/librcal.a $(SYMBOL_PROBES)
test: $(TEST_BUILD)
	$(RUN_UNIT)
	$(RUN_SANITIZE)
	$(RUN_ARM)
	$(RUN_SYMBOLS)
	$(RUN_LINT)
	@echo "make test: all checks passed"

bench: $(BENCH_host-double) $(BENCH_host-float) $(BINS) $(B)/firmware/cortex-m4f/librcal.a \
    $(B)/firmware/cortex-m7/librcal.a
	@tools/bench --arm $(B)/firmware/cortex-m4f --arm $(B)/firmware/cortex-m7 $(BENCH_host-double) $(BENCH_host-float)

install: $(BINS)
	install -d $(PREFIX)/bin
	install -m 755 $(BINS) $(PREFIX)/bin/

clean:
	rm -rf $(B)
