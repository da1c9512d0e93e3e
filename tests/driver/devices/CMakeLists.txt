# What every camera source shares, tested without a device: the USB watcher, the device clock
# mapper and the reconnect (driver/include/ropetrack/driver/reconnector.hpp).
ropetrack_add_test(devices_unit_test SOURCES usb_watcher_test.cpp clock_mapper_test.cpp reconnector_test.cpp
                   LIBS ropetrack_driver)
