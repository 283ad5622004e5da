# btf: low-pass-filtered BTF container, .pbtf files, importers (folders and zip archives), the
# low-pass filter, direction interpolation and synthesis. libzip reads zip archives; zlib gives
# the .pbtf CRC-32; Imath's half converts float16 (docs/design.md, "Dependencies").
find_package(ZLIB REQUIRED)
find_package(Imath CONFIG REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pelt_module(btf pelt_strands)
target_link_libraries(pelt_btf PRIVATE ZLIB::ZLIB PkgConfig::LIBZIP Imath::Imath)
