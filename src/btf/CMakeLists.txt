# btf: low-pass-filtered BTF container, .pbtf files, importers (folders and zip archives), the
# low-pass filter, direction interpolation and synthesis. zlib inflates zip entries and gives CRC-32.
find_package(ZLIB REQUIRED)
pelt_module(btf pelt_strands)
target_link_libraries(pelt_btf PRIVATE ZLIB::ZLIB)
