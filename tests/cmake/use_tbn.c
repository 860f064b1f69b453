/* Links through the imported target tbn::tbn and checks one call and the
 * version the package reported. */
#include <stdio.h>
#include <string.h>
#include <tbn.h>

int main(void)
{
    const float p0[3] = {0, 0, 0}, p1[3] = {2, 0, 0}, p2[3] = {0, 1, 0};
    const float uv0[2] = {0, 0}, uv1[2] = {1, 0}, uv2[2] = {0, 1};
    float t[3], b[3];
    tbn_status s = tbn_triangle_basis(p0, p1, p2, uv0, uv1, uv2, t, b);
    printf("libtbn %s through CMake: %s, T = (%g %g %g)\n", tbn_version_string(), tbn_status_string(s), t[0], t[1],
           t[2]);
    return s == TBN_OK && t[0] == 2.0f && strcmp(tbn_version_string(), TBN_PACKAGE_VERSION) == 0 ? 0 : 1;
}
