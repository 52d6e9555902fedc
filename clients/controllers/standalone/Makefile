# The controller examples built against an installed fieldsim with
# pkg-config (PKG_CONFIG_PATH=<prefix>/lib/<multiarch>/pkgconfig when the
# prefix is not /usr):   make -f <prefix>/share/fieldsim/examples/Makefile
SRC_DIR    ?= $(dir $(lastword $(MAKEFILE_LIST)))
PKG_CONFIG ?= pkg-config
CFLAGS     ?= -O2 -Wall
override CFLAGS += -std=c17 -D_XOPEN_SOURCE=700 $(shell $(PKG_CONFIG) --cflags fieldsim-client)
override LDLIBS += $(shell $(PKG_CONFIG) --libs fieldsim-client) -lm

all: forwarder-track shovel-cycle

%-track: $(SRC_DIR)%_track.c
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(LDLIBS)
%-cycle: $(SRC_DIR)%_cycle.c
	$(CC) $(CFLAGS) $(LDFLAGS) -o $@ $< $(LDLIBS)
