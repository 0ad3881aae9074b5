# cmake -DIN=file -DOUT=file.c -DSYM=name -DNAME=name -DTEXT=0|1 -P embed_file.cmake
# Text files get a terminating NUL (OpenCL takes C strings); binaries are
# 4-byte aligned because Vulkan reads SPIR-V as uint32_t words.
file(READ ${IN} hex HEX)
string(LENGTH "${hex}" nhex)
math(EXPR n "${nhex} / 2")
if(TEXT)
  string(APPEND hex "00")
endif()
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "((0x..,){16})" "\\1\n" bytes "${bytes}")
file(WRITE ${OUT} "/* Generated from ${IN}. Do not edit. */
#include \"core/embed.h\"
_Alignas(4) static const unsigned char data[] = {
${bytes}
};
const struct rx_embedded ${SYM} = {\"${NAME}\", data, ${n}};
")
