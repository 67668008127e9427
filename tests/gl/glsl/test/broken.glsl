// Deliberately broken: test_shader.cpp expects the compile error at line 6 of this file.
/* A block comment
   over two lines */

float brokenHelper() {
    return undeclaredInBroken;
}
