/*
 * libtbn: the math between a mesh, its textures and its lighting.
 *
 * One header, plain C11 (usable from C++), no allocation, no global state:
 * every function is reentrant and may be called from many threads at once on
 * shared read-only inputs. Working memory, where a function needs any, comes
 * from the caller through a scratch buffer whose size a companion
 * tbn_*_scratch_size function returns.
 *
 * Contents
 *   1. Version and status        tbn_version_string, tbn_status_string
 *   2. Meshes and triangle bases tbn_mesh, tbn_triangle_basis
 *   3. Vertex tangents           tbn_vertex_tangents
 *   4. MikkTSpace tangents       tbn_mikk_tangents
 *   5. Images and height maps    tbn_image, tbn_height_to_normal
 *   6. Normal encodings          tbn_encode_normals, tbn_decode_normals, tbn_oct_*
 *   7. Frames, light, bump and displacement
 *                                tbn_frame, tbn_light_to_tangent, tbn_bump_*, tbn_displace*
 *   8. Surfaces, texel maps and normal-map spaces
 *                                tbn_surface_point, tbn_texel_map, tbn_texel_dilate,
 *                                tbn_object_to_tangent_map, tbn_tangent_to_object_map
 *   9. Ray casting               tbn_bvh_size, tbn_bvh_build, tbn_bvh_raycast
 *  10. Normal-map mip levels and blending
 *                                tbn_normal_mip, tbn_blend_normal, tbn_blend_normal_maps
 *  11. Baking from a detailed mesh
 *                                tbn_bake_options, tbn_bake_rows, tbn_average_normals
 *
 * Conventions shared by every function (doc/conventions.md draws them):
 *   - Vectors are float arrays: float v[3]; tangents float t[4], xyz then w = +1 or -1.
 *   - Handedness: B = w * (N x T). The TBN matrix has rows T, B, N, so a vector v
 *     in object space is v' = [T; B; N] v in tangent space.
 *   - Vertex arrays are strided: a pointer, a count and a stride in bytes, where
 *     0 means tightly packed. Any stride at least as large as the element is
 *     accepted.
 *   - Indices are uint32_t, three per triangle; a NULL index pointer means the
 *     vertices are taken in order, three per triangle.
 *   - Alignment: every array argument (indices, vertex arrays, tangents, the
 *     small vectors such as float v[3], outputs, image pixels, encoded normals
 *     and scratch) may start at any byte address, and a stride need not be a
 *     multiple of anything. The library reads and writes them through memcpy,
 *     which compiles to plain loads and stores (no call), so a vertex struct
 *     packed to odd offsets or a file image in memory is read where it lies.
 *     The structs passed by pointer (tbn_mesh, tbn_image, tbn_height_options,
 *     tbn_surface, tbn_hit, tbn_bake_options) and arrays of tbn_texel are
 *     ordinary C objects and need their natural alignment.
 *   - Overlap: the functions on single vectors (tbn_triangle_basis, tbn_oct_*,
 *     tbn_frame, tbn_to_tangent, tbn_from_tangent, tbn_bump_*, tbn_displace,
 *     tbn_blend_normal)
 *     read every input before they write, so an output may overlap any input,
 *     exactly or partly, by any number of bytes. The outputs of a function with
 *     two (tbn_triangle_basis, tbn_height_bump) must not overlap each other.
 *     Every other function's outputs must not overlap its inputs or scratch,
 *     except where its entry says so (tbn_displace_mesh can work in place).
 *   - A function that can fail returns tbn_status and, on failure, writes
 *     nothing to any of its outputs.
 *   - An enum argument out of range gives TBN_E_RANGE, except tbn_format and
 *     tbn_encoding values, which give TBN_E_FORMAT.
 *   - Images: row 0 is the first row in memory. Texture coordinate (u, v) maps
 *     to column u*width and row v*height (v = 0 is row 0); texel i has its centre
 *     at (i + 0.5) / size. Meshes whose v runs upward pass 1 - v.
 */
#ifndef TBN_H
#define TBN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ======================================================================
 * 1. Version and status
 * ====================================================================== */

/* The version of this header. tbn_version_string() gives the library's, which
 * may differ when a program runs against a newer shared library. */
#define TBN_VERSION_MAJOR 0
#define TBN_VERSION_MINOR 1
#define TBN_VERSION_PATCH 0
#define TBN_VERSION_STRING "0.1.0"

/* What a fallible function returns. Every value but TBN_OK means the call
 * wrote nothing to its outputs. */
typedef enum tbn_status {
    TBN_OK = 0,       /* success */
    TBN_E_NULL,       /* a required pointer is NULL */
    TBN_E_RANGE,      /* a count, index, size, stride or enum value is out of range, or a size overflows */
    TBN_E_DEGENERATE, /* the input has no unique answer (e.g. a zero-area UV triangle) */
    TBN_E_SCRATCH,    /* scratch is NULL or smaller than the _scratch_size function asks */
    TBN_E_FORMAT      /* a pixel format or encoding the function does not take */
} tbn_status;

/* A short English description of a status, e.g. "a required pointer is NULL".
 * Never NULL: values outside the enum give "unknown tbn_status". The string is
 * static and must not be freed. */
const char *tbn_status_string(tbn_status status);

/* The library's version as "MAJOR.MINOR.PATCH". Never NULL; static. */
const char *tbn_version_string(void);

/* ======================================================================
 * 2. Meshes and triangle bases
 * ====================================================================== */

/* A triangle mesh as the caller stores it. Nothing is copied or kept.
 *   positions: 3 floats a vertex, normals: 3 floats a vertex (unit length
 *   expected; functions that use them normalise internally), texcoords: 2 floats
 *   a vertex. Each *_stride is the distance in bytes between consecutive
 *   vertices' elements, 0 meaning packed (12, 12 and 8 bytes).
 *   indices: index_count uint32_t, three per triangle, each < vertex_count; NULL
 *   means a non-indexed triangle list of vertex_count vertices (a multiple of 3).
 * A function that does not need an attribute ignores its pointer and stride. */
typedef struct tbn_mesh {
    const float    *positions;  size_t positions_stride;
    const float    *normals;    size_t normals_stride;
    const float    *texcoords;  size_t texcoords_stride;
    size_t          vertex_count;
    const uint32_t *indices;    size_t index_count;
} tbn_mesh;

/* Solves the 2x2 UV system of one triangle for its unnormalised tangent T and
 * bitangent B (Lengyel 2001):
 *     Q1 = s1 T + t1 B,   Q2 = s2 T + t2 B,
 * with Q1 = p1 - p0, Q2 = p2 - p0, (s1, t1) = uv1 - uv0, (s2, t2) = uv2 - uv0.
 * T is dP/du and B is dP/dv over the triangle: their lengths are position units
 * per UV unit. Works in double precision and rounds the results to float.
 * Returns:
 *   TBN_E_NULL when any pointer is NULL.
 *   TBN_E_DEGENERATE when the UV triangle has no unique solution: its UVs are
 *     coincident or collinear, or the determinant d = s1 t2 - s2 t1 is within
 *     rounding of zero, |d| <= FLT_EPSILON (|s1 t2| + |s2 t1|). The test is
 *     scale-invariant: scaling every UV by any factor does not change which
 *     triangles are degenerate. Also when any input is NaN or Inf, or when T
 *     or B would overflow float.
 * Degenerate positions (a zero-area triangle in space with a proper UV
 * triangle) are not an error: T and B are then parallel or zero, which is the
 * exact answer. */
tbn_status tbn_triangle_basis(const float p0[3], const float p1[3], const float p2[3],
                              const float uv0[2], const float uv1[2], const float uv2[2],
                              float tangent[3], float bitangent[3]);

/* ======================================================================
 * 3. Vertex tangents
 * ====================================================================== */

/* How tbn_vertex_tangents weighs the triangles around a vertex. */
typedef enum tbn_weighting {
    TBN_WEIGHT_LENGYEL = 0, /* sum the unnormalised per-triangle T and B (Lengyel 2001, three.js) */
    TBN_WEIGHT_AREA,        /* unit per-triangle directions weighted by the triangle's area */
    TBN_WEIGHT_ANGLE        /* unit per-triangle directions weighted by the corner angle at the vertex */
} tbn_weighting;

/* The exact number of scratch bytes tbn_vertex_tangents needs for a mesh of
 * vertex_count vertices: 32 * vertex_count + 64 (per vertex the float sums of
 * T and B, padded to 32 bytes, plus 64 spare bytes so that a buffer of any
 * alignment will do). Returns 0 when that overflows size_t. */
size_t tbn_vertex_tangents_scratch_size(size_t vertex_count);

/* Per-vertex unit tangents with handedness, for meshes whose normal maps were
 * not baked with MikkTSpace (for those, use tbn_mikk_tangents).
 * Each triangle's T = dP/du and B = dP/dv (the solve of tbn_triangle_basis)
 * are summed into the three vertices it uses, then per vertex, with n the
 * unit normal:
 *     T' = normalize(T - n (n . T)),   w = -1 if (n x T) . B < 0, else +1,
 * so that B' = w (n x T') points along increasing v. tangents receives
 * vertex_count * 4 floats, packed: T'.x, T'.y, T'.z, w.
 * weighting chooses what is summed:
 *   TBN_WEIGHT_LENGYEL: T and B as solved, so triangles that are large in space
 *     and small in UV weigh more. On every vertex that a solvable triangle uses,
 *     the result agrees with three.js BufferGeometry.computeTangents to float
 *     precision (1e-5 per component in the tests, usually a few 1e-7), w
 *     included. The fastest: an AVX2 kernel where the CPU has it.
 *   TBN_WEIGHT_AREA: T/|T| and B/|B| times the triangle's area in space.
 *   TBN_WEIGHT_ANGLE: T/|T| and B/|B| times the triangle's angle at the
 *     vertex, in space; independent of how a surface is split into triangles.
 * Rules:
 *   A triangle whose UVs give no unique solve contributes nothing: exactly the
 *   triangles for which tbn_triangle_basis returns TBN_E_DEGENERATE
 *   (coincident or collinear UVs, a determinant within rounding of zero, any
 *   NaN or Inf position or UV, a T or B beyond float range). Under AREA and
 *   ANGLE a triangle whose T or B is the zero vector also contributes
 *   nothing. Corners may repeat a vertex.
 *   Normals need not be unit: they are normalised here. A normal that is zero
 *   or has a NaN or Inf component is taken as (0, 0, 1).
 *   The fallback: a vertex with nothing usable (no solvable triangle uses it,
 *   its summed T is zero or has overflowed float, or T is parallel to n within
 *   float rounding, |T - n (n . T)| <= 2^-20 |T|) gets the first vector of the
 *   orthonormal basis of Duff et al. 2017 ("Building an Orthonormal Basis,
 *   Revisited") on n: with s = -1 if the sign bit of n.z is set, else +1, and
 *   a = -1 / (s + n.z), T' = (1 + s n.x^2 a, s n.x n.y a, -s n.x) and w = +1.
 *   It is continuous in n except where n.z changes sign; n = (0, 0, +-1) gives
 *   (1, 0, 0). A vertex whose summed B has overflowed float gets w = +1.
 *   Hence the output is never NaN or Inf, whatever the input: T' is unit length
 *   and orthogonal to n within float rounding and w is +1 or -1. Each sum is
 *   rescaled by a power of two before it is normalised, so sums of any finite
 *   magnitude, however large or small, are normalised without overflow or
 *   underflow; under TBN_WEIGHT_LENGYEL, scaling every position by a power of two
 *   changes no bit (as long as T and B stay within float range).
 *   Indexed and non-indexed meshes, packed or interleaved (any strides), give
 *   the same bits for the same triangles; so do the SIMD and scalar paths.
 * Arguments:
 *   mesh: positions, normals and texcoords are all required; indices may be
 *     NULL for a non-indexed triangle list (then index_count is ignored and
 *     vertex_count must be a multiple of 3). Strides are in bytes, 0 for
 *     packed, otherwise at least the element (12, 12 and 8 bytes).
 *   tangents: room for vertex_count * 4 floats.
 *   scratch: at least tbn_vertex_tangents_scratch_size(vertex_count) bytes;
 *     its contents on return are unspecified.
 * Returns TBN_OK, or, writing nothing to tangents:
 *   TBN_E_NULL when mesh, positions, normals, texcoords or tangents is NULL.
 *   TBN_E_RANGE when weighting is not a tbn_weighting; a stride is non-zero and
 *     smaller than its element; the corner count (index_count, or vertex_count
 *     without indices) is not a multiple of 3; an index is >= vertex_count; or
 *     the size of an array or of the scratch overflows size_t.
 *   TBN_E_SCRATCH when scratch is NULL or scratch_size is too small.
 * Reentrant: any number of threads may call it at once on shared read-only
 * meshes, each with its own tangents and scratch. Time and memory traffic are
 * linear in the vertex and index counts: one pass over the indices to check
 * them, one over the triangles, one over the vertices. */
tbn_status tbn_vertex_tangents(const tbn_mesh *mesh, tbn_weighting weighting,
                               float *tangents, void *scratch, size_t scratch_size);

/* ======================================================================
 * 4. MikkTSpace tangents
 * ====================================================================== */

/* Bytes of scratch tbn_mikk_tangents needs for this mesh. Depends only on
 * mesh->vertex_count, whether mesh->indices is NULL, and mesh->index_count;
 * the pointers are not read. Exact: the function asks for no more and no
 * less. Returns 0 when mesh is NULL or when the size overflows size_t or the
 * counts exceed 4294967280 (0xFFFFFFF0); tbn_mikk_tangents then returns
 * TBN_E_RANGE. About 150 bytes a triangle plus 25 to 40 bytes a vertex. */
size_t tbn_mikk_scratch_size(const tbn_mesh *mesh);

/* MikkTSpace tangents (Mikkelsen 2008), equal to what genTangSpaceDefault of
 * the reference mikktspace.c gives for the same triangles: one tangent per
 * triangle corner, so corner_tangents holds index_count tangents (vertex_count
 * when indices is NULL), 4 floats each, in corner order. xyz is the
 * normalised angle-weighted sum v of the corner's projected derivatives (see
 * below), a unit vector to float rounding (length within 1e-5 of 1) unless v
 * is shorter than 2^-63 (about 1.1e-19, where its squared length is no longer
 * a normal float): contributions that cancel, that all lie along the normal,
 * or that are themselves subnormal (normals far from unit length, derivatives
 * that underflow float). Then xyz is what the reference computes:
 *   - v itself, unnormalised, when every component of v is at most FLT_MIN in
 *     magnitude: (0, 0, 0) or a subnormal vector;
 *   - v times 1 / sqrtf(its squared length), that squared length rounded to a
 *     subnormal float: a length between 0.70 and 1.59;
 *   - (1, 0, 0) when that squared length rounds to zero (the reference then
 *     divides by zero).
 * w = +1 or -1 is the reference's fSign, the UV orientation
 * (+1 where the UV triangle is counter-clockwise, u toward +x and v toward +y
 * of the UV plane), and the bitangent is B = w (N x T).
 *
 * As the reference does, the function welds corners whose position, normal
 * and UV compare equal (-0 equals +0; NaN equals nothing), so the result does
 * not depend on how the caller indexed the mesh: an indexed mesh and the same
 * triangles unindexed, or with vertices duplicated, give the same tangents.
 * Tangents are averaged, weighted by the corner angle, over the triangles
 * around a welded vertex that are connected through shared edges and whose UV
 * orientation agrees, after projection onto the plane of the vertex normal;
 * mirrored UVs therefore split into two tangents at the seam. Triangles with
 * two equal positions take the tangent of the first good corner welded to
 * theirs; triangles whose UVs have no area join their neighbours' average
 * without contributing to it. A corner that nothing reaches gets (1, 0, 0, -1),
 * the reference's default; an all-degenerate mesh gives that everywhere.
 *
 * The reference's quirks are kept, for finite input: its BuildNeighborsFast
 * leaves the last run of its edge sort (the edges whose smaller welded index
 * is the largest) in the order its quicksort left it, and may then leave
 * shared edges there unpaired; this function pairs them exactly as it does
 * (doc/mikktspace.md). The time stays linear in expectation whatever the
 * topology (many triangles on one edge, one vertex in every triangle); an
 * input built against the reference's fixed quicksort pivots could make that
 * last run cost more than 64 times the edge count to reproduce, and is then
 * paired in face order instead (the reference with its sort completed).
 *
 * To store one tangent per vertex, weld the corners afterwards (corners with
 * equal position, normal, UV and tangent share a vertex) or split vertices
 * whose corners disagree; do not reuse the input's indexing as it is. For
 * glTF, whose texture coordinates put v = 0 at the top of the image, pass the
 * file's UVs unchanged and store -w: see doc/mikktspace.md.
 *
 * Normals are used as given (the reference does not normalise them); they
 * should be unit length. NaN and Inf inputs give finite outputs; finite inputs
 * so large that float arithmetic overflows (where the reference answers NaN)
 * give (1, 0, 0) with the orientation's sign. Never writes NaN or Inf.
 *
 *   mesh: positions, normals and texcoords required; indices may be NULL (a
 *     triangle list of vertex_count corners); a corner count that is not a
 *     multiple of 3, a stride smaller than its element, or an index >=
 *     vertex_count gives TBN_E_RANGE.
 *   corner_tangents: 4 floats a corner, packed. NULL gives TBN_E_NULL.
 *   scratch, scratch_size: at least tbn_mikk_scratch_size(mesh) bytes; NULL
 *     or smaller gives TBN_E_SCRATCH (also for an empty mesh).
 * Returns TBN_OK, or an error having written nothing. Thread safety: no state
 * is kept; calls may run at once on shared inputs with separate scratch. */
tbn_status tbn_mikk_tangents(const tbn_mesh *mesh, float *corner_tangents, void *scratch, size_t scratch_size);

/* ======================================================================
 * 5. Images and height maps
 * ====================================================================== */

/* Pixel formats. Channels are stored in the order given, unsigned integer
 * channels little-endian (the host's order on every platform libtbn supports),
 * floats as IEEE-754 binary32. */
typedef enum tbn_format {
    TBN_FORMAT_R8, TBN_FORMAT_R16, TBN_FORMAT_R32F,   /* one channel: heights */
    TBN_FORMAT_RG8, TBN_FORMAT_RG16,                  /* two-channel normal maps, Z rebuilt */
    TBN_FORMAT_RGB8, TBN_FORMAT_RGBA8, TBN_FORMAT_RGB16, TBN_FORMAT_RGBA16,
    TBN_FORMAT_RGB32F                                 /* unit vectors, not encoded */
} tbn_format;

/* An image the caller owns. row_stride is the distance in bytes between the
 * starts of consecutive rows, 0 meaning packed (width * bytes per pixel). Row 0
 * is the first row in memory. Functions that only read an image never write
 * through pixels. */
typedef struct tbn_image {
    void      *pixels;
    uint32_t   width, height;
    size_t     row_stride;
    tbn_format format;
} tbn_image;

/* How texel indices outside [0, size) are brought back. */
typedef enum tbn_wrap {
    TBN_WRAP_CLAMP = 0, /* the edge texel */
    TBN_WRAP_REPEAT,    /* index modulo size */
    TBN_WRAP_MIRROR     /* reflected with the edge texel repeated: -1 -> 0, size -> size - 1 */
} tbn_wrap;

/* The green-channel convention of a tangent-space normal map. */
typedef enum tbn_green {
    TBN_GREEN_UP = 0,   /* OpenGL, Blender, glTF: +Y toward decreasing row index */
    TBN_GREEN_DOWN      /* DirectX, Unreal: +Y toward increasing row index */
} tbn_green;

/* The derivative filter that turns heights into slopes. Each is scaled so that
 * on a ramp h = a * column (or a * row) the slope it sees is exactly a per
 * texel: one strength means the same thing with every filter. */
typedef enum tbn_filter {
    TBN_FILTER_CENTRAL = 0, /* (h[x+1] - h[x-1]) / 2 */
    TBN_FILTER_FORWARD,     /* h[x+1] - h[x]: sharpest, but half a texel off centre */
    TBN_FILTER_SOBEL,       /* 3x3: derivative [-1 0 1] along the axis, smoothing [1 2 1] across, / 8 */
    TBN_FILTER_SCHARR,      /* 3x3: derivative [-1 0 1], smoothing [3 10 3], / 32 */
    TBN_FILTER_PREWITT,     /* 3x3: derivative [-1 0 1], smoothing [1 1 1], / 6 */
    TBN_FILTER_SOBEL5       /* 5x5: derivative [-1 -2 0 2 1], smoothing [1 4 6 4 1], / 128 */
} tbn_filter;

/* How heights become a normal map. tbn_height_options_default fills
 * strength 1, TBN_FILTER_CENTRAL, TBN_WRAP_REPEAT on both axes, TBN_GREEN_UP.
 *   strength: scales the slope. Heights are read as value / max for R8 and
 *     R16 (so in [0, 1]) and as given for R32F, and one unit of height per
 *     texel is a 45 degree slope at strength 1. Negative values turn bumps
 *     into dents; 0 gives a flat map. Must be finite.
 *   filter: the derivative filter (tbn_filter).
 *   wrap_u, wrap_v: how the filter reads past the left/right and top/bottom
 *     edges (tbn_wrap): repeat for tiling textures, clamp or mirror otherwise.
 *   green: the green-channel convention written (tbn_green). */
typedef struct tbn_height_options {
    float strength;
    tbn_filter filter;
    tbn_wrap wrap_u, wrap_v;
    tbn_green green;
} tbn_height_options;

/* Fills options with the defaults above. Does nothing when options is NULL. */
void tbn_height_options_default(tbn_height_options *options);

/* Turns a height map into a tangent-space normal map of the same size.
 * With dh/dx the filter's slope along the row (toward +u) and dh/dy its slope
 * down the image (toward increasing row), each texel gets the unit normal
 *     n = normalize(-strength * dh/dx, -strength * dh/dy, 1)
 * expressed in the map's X, Y: X toward +u; Y = -(that down-the-image
 * component) for TBN_GREEN_UP, as is for TBN_GREEN_DOWN. The green flip acts
 * on the signed value, so a flat texel is (128, 128, 255) in 8 bits in both
 * conventions. TBN_FILTER_PREWITT with TBN_GREEN_DOWN and strength = amplitude
 * is the filter of DirectXTex's ComputeNormalMap (its default wrap is
 * TBN_WRAP_REPEAT, its CNMAP_MIRROR_U/V are TBN_WRAP_MIRROR).
 * Inputs (height->format): TBN_FORMAT_R8, TBN_FORMAT_R16 (value / max) and
 * TBN_FORMAT_R32F (as given; NaN and +-Inf heights read as 0, finite heights
 * are clamped to +-1e30 so that no filter sum overflows).
 * Outputs (normal->format): RGB8, RGBA8, RGB16, RGBA16 store
 * round((0.5 n + 0.5) * max) per component, halves rounded up, alpha at max;
 * RG8 and RG16 store x and y only (for BC5; z is rebuilt as sqrt(1 - x^2 - y^2));
 * RGB32F stores the unit vector as floats. Each slope component, after the
 * strength, is clamped to +-2^60, so huge strengths give edge-on normals, never
 * NaN.
 *   height, normal: images of the same width and height, each checked as
 *     tbn_image describes (NULL image or pixels: TBN_E_NULL; zero size, a row
 *     stride below a row, a span that overflows: TBN_E_RANGE); sizes that
 *     differ or pixel spans that overlap: TBN_E_RANGE; a height format that is
 *     not R8, R16 or R32F, or a normal format that is one of those:
 *     TBN_E_FORMAT (an unknown format too).
 *   options: NULL for the defaults; a filter, wrap or green value outside its
 *     enum, or a NaN or infinite strength: TBN_E_RANGE.
 * Every instruction set (scalar, SSE2, AVX2, AVX-512) writes the same bytes.
 * Nothing is written unless the call returns TBN_OK. No allocation; about
 * 40 KB of stack. Thread-safe: any number of calls may run at once, also on
 * one shared height map (see tbn_height_to_normal_rows for splitting one map). */
tbn_status tbn_height_to_normal(const tbn_image *height, const tbn_height_options *options, tbn_image *normal);

/* As tbn_height_to_normal, but writes the rows [row_begin, row_end) of normal
 * only, reading whatever height rows the filter needs. Bands computed by
 * separate calls (on separate threads, say) are bit for bit the rows one whole
 * call writes. row_begin == row_end is a valid empty call.
 *   row_begin > row_end or row_end > height: TBN_E_RANGE; otherwise as
 *   tbn_height_to_normal. */
tbn_status tbn_height_to_normal_rows(const tbn_image *height, const tbn_height_options *options,
                                     tbn_image *normal, uint32_t row_begin, uint32_t row_end);

/* The bump-mapping slopes of a height map at texture coordinate (u, v), for
 * tbn_bump_perturb: N' = normalize(N + bu T + bv B) with unit T along +u and
 * unit B along +v (down the image). They are the slopes the height-to-normal
 * filters see, with the same strength, filter and wrap modes: at a texel
 * centre ((i + 0.5) / width, (j + 0.5) / height),
 *     bu = -strength * dh/dx,  bv = -strength * dh/dy (toward increasing row),
 * so normalize(bu, bv, 1) is that texel of a TBN_GREEN_DOWN normal map, and
 * of a TBN_GREEN_UP map with y negated. Between centres the four neighbouring
 * texels' (bu, bv) are interpolated bilinearly, the neighbours found with
 * wrap_u and wrap_v. options->green does not change bu and bv: they are always
 * along T and B.
 *   height: as for tbn_height_to_normal (R8, R16 or R32F, else TBN_E_FORMAT).
 *   options: NULL for the defaults; out-of-range values: TBN_E_RANGE.
 *   u, v: any finite values (wrapped as the wrap modes say; as in
 *     tbn_sample_bilinear, texel coordinates are clamped to +-2^40 texels
 *     first); NaN or Inf: TBN_E_RANGE.
 *   bu, bv: non-NULL (TBN_E_NULL); written only on TBN_OK.
 * Costs four filter evaluations; thread-safe. */
tbn_status tbn_height_bump(const tbn_image *height, const tbn_height_options *options, float u, float v,
                           float *bu, float *bv);

/* ======================================================================
 * 6. Normal encodings
 * ====================================================================== */

/* Compact storage formats for unit vectors (vertex normals, normal-map texels).
 * Byte layouts, all little-endian, components in the order x, y, z:
 *   UNORM8   3 bytes: uint8  c = round((0.5 n + 0.5) * 255) per component
 *   UNORM16  6 bytes: uint16 c = round((0.5 n + 0.5) * 65535)
 *   SNORM8   3 bytes: int8   c = round(n * 127)
 *   SNORM16  6 bytes: int16  c = round(n * 32767)
 *   RG8      2 bytes: x, y as UNORM8; z is not stored
 *   RG16     4 bytes: x, y as UNORM16
 *   OCT16    2 bytes: two int8,  x then y, c = round(clamp(e, -1, 1) * 127)
 *   OCT24    3 bytes: one 24-bit word, x in bits 0-11, y in bits 12-23, each a
 *                     12-bit two's-complement c = round(clamp(e, -1, 1) * 2047)
 *   OCT32    4 bytes: two int16, x then y, c = round(clamp(e, -1, 1) * 32767)
 *   OCTnn_PRECISE     the layout of OCTnn, with the code chosen as below
 * where e = tbn_oct_encode(n) and round() takes halves away from zero (the
 * UNORM halves, which are all positive, go up).
 * The octahedral map (Meyer et al. 2010; Cigolle et al. 2014, "A Survey of
 * Efficient Representations for Independent Unit Vectors", JCGT 3(2)) projects
 * n onto the octahedron |x| + |y| + |z| = 1, keeps (x, y) for the upper half
 * and folds the lower half over the diagonals: e = ((1 - |y|) sign x,
 * (1 - |x|) sign y) when z < 0, with sign 0 = +1. The PRECISE variants try the
 * four codes around e (floor and ceiling of each field) and keep the one whose
 * decoded vector is closest in angle to n: about a third less maximum error
 * for the same bytes, at a few times the encoding cost. Decoding does not
 * care which variant wrote a code.
 * doc/encodings.md tabulates the measured mean and maximum angular error of
 * each encoding and advises which to choose. */
typedef enum tbn_encoding {
    TBN_ENC_UNORM8,  TBN_ENC_UNORM16,   /* 3 components: c = round((0.5 n + 0.5) * max) */
    TBN_ENC_SNORM8,  TBN_ENC_SNORM16,   /* 3 components: c = round(n * max) */
    TBN_ENC_RG8,     TBN_ENC_RG16,      /* x, y as unorm; decode rebuilds z = sqrt(1 - x^2 - y^2) >= 0 */
    TBN_ENC_OCT16,   TBN_ENC_OCT24,   TBN_ENC_OCT32,          /* octahedral, 2 x 8/12/16 bits */
    TBN_ENC_OCT16_PRECISE, TBN_ENC_OCT24_PRECISE, TBN_ENC_OCT32_PRECISE  /* best of the 4 neighbours */
} tbn_encoding;

/* Bytes one normal takes in encoding: 3, 6, 3, 6, 2, 4, 2, 3, 4, 2, 3, 4 in
 * the order of the enum; 0 for a value that is not a tbn_encoding. */
size_t tbn_encoding_size(tbn_encoding encoding);

/* Encodes count normals into out, packed: normal i takes bytes
 * [i * size, (i + 1) * size) with size = tbn_encoding_size(encoding).
 * Inputs need not be unit length: the direction is encoded. Vectors of any
 * finite non-zero length are normalised first, without overflow or underflow
 * however large or small they are (a scaled copy of a vector gets the same
 * code, up to rounding when the direction lies on a code boundary). Zero
 * vectors and vectors with a NaN or Inf component encode as +Z. RG8 and RG16 keep the upper hemisphere only: a normal with
 * z < 0 encodes as its mirror image (x, y, -z), i.e. x and y are kept.
 * The result is bit-identical on every SIMD path and the scalar one.
 *   normals: count vectors of 3 floats, stride bytes apart (0 = packed, 12).
 *   out: count * size bytes.
 *   Returns TBN_E_FORMAT for an unknown encoding (checked first); TBN_E_NULL
 *   when normals or out is NULL (even when count is 0); TBN_E_RANGE for a stride in 1..11 or
 *   when count * size or the span of the normals overflows. count 0 writes
 *   nothing and returns TBN_OK. On failure nothing is written.
 * Thread-safe; no allocation. */
tbn_status tbn_encode_normals(tbn_encoding encoding, const float *normals, size_t count, size_t stride,
                              void *out);

/* Decodes count packed codes (as tbn_encode_normals writes them) into unit
 * vectors of 3 floats, stride bytes apart (0 = packed, 12).
 * Every code decodes to a unit vector (length 1 within a few float ulps):
 *   UNORM: (2c - max) / max per component, normalised.
 *   SNORM: max(c, -max) / max per component (so -128 and -32768 read as -1,
 *     as graphics APIs do), normalised; the all-zero code, the only one
 *     that has no direction, decodes as +Z.
 *   RG: x, y as UNORM, z = sqrt(max(0, 1 - x^2 - y^2)), normalised; codes
 *     outside the unit disc thus decode onto the equator.
 *   OCT: the fields as snorm, clamped like SNORM (-128, -2048 and -32768 read
 *     as -1), unfolded by tbn_oct_decode, normalised. Computed in exact
 *     integer arithmetic before the normalisation.
 * The result is bit-identical on every SIMD path and the scalar one.
 *   in: count * tbn_encoding_size(encoding) bytes.
 *   normals: count vectors, stride bytes apart.
 *   Returns TBN_E_FORMAT for an unknown encoding (checked first); TBN_E_NULL
 *   when in or normals is NULL (even when count is 0); TBN_E_RANGE for a stride in
 *   1..11 or when a size overflows. On failure nothing is written.
 * Thread-safe; no allocation. */
tbn_status tbn_decode_normals(tbn_encoding encoding, const void *in, size_t count, float *normals,
                              size_t stride);

/* The unquantised octahedral map of one vector: e in [-1, 1]^2, as defined
 * above. n need not be unit length; a zero vector or one with a NaN or Inf
 * component gives e = (0, 0), the code of +Z. Does nothing when n or e is
 * NULL. */
void tbn_oct_encode(const float n[3], float e[2]);

/* The inverse of tbn_oct_encode: the unit vector of octahedral coordinates e.
 * Components are clamped to [-1, 1] first; a NaN component reads as 0. Every
 * e gives a unit vector. Does nothing when e or n is NULL. */
void tbn_oct_decode(const float e[2], float n[3]);

/* ======================================================================
 * 7. Frames, light vectors, bump and displacement
 * ====================================================================== */

/* Builds the orthonormal tangent frame of one vertex: frame[0..2] = T,
 * frame[3..5] = B, frame[6..8] = N, the rows of the matrix that takes object
 * space to tangent space.
 * N is normal normalised. T is tangent[0..2] made orthogonal to N
 * (Gram-Schmidt: T - N (N.T)) and normalised, so slightly non-orthogonal or
 * non-unit input (interpolated, quantised or hand-made frames) still gives an
 * orthonormal frame. B = w (N x T) with w = -1 when tangent[3] < 0 and +1
 * otherwise (+0, -0 and NaN give +1). Works in double precision.
 * Degenerate input has a deterministic fallback, so the frame is always
 * orthonormal and finite:
 *   - a zero normal, or one with a NaN or Inf component, gives N = (0, 0, 1);
 *   - a tangent that is zero, has a NaN or Inf component, or lies within float
 *     rounding of N's direction (|T - N (N.T)| <= FLT_EPSILON |T|) is replaced
 *     by the tangent of the branchless basis of Duff et al. 2017 ("Building an
 *     Orthonormal Basis, Revisited"), a function of N alone; for N = (0, 0, 1)
 *     that tangent is (1, 0, 0).
 * Any finite input, however large or small, gives a finite frame. */
void tbn_frame(const float normal[3], const float tangent[4], float frame[9]);

/* Object space to tangent space: out = [T; B; N] v = (T.v, B.v, N.v), with the
 * rows as tbn_frame writes them. Plain float arithmetic: the frame is used as
 * given (not re-orthonormalised), out is not normalised, and NaN or Inf in v or
 * frame propagate by IEEE rules (a zero v gives a zero out). */
void tbn_to_tangent(const float frame[9], const float v[3], float out[3]);

/* Tangent space to object space: out = T v[0] + B v[1] + N v[2], the transpose
 * of tbn_to_tangent and its inverse for an orthonormal frame. Arithmetic,
 * NaN and Inf as in tbn_to_tangent. */
void tbn_from_tangent(const float frame[9], const float v[3], float out[3]);

/* The unit vector from each vertex toward a light, in that vertex's tangent
 * space: out[i] = normalize([T; B; N] L), with the frame tbn_frame builds from
 * the vertex's normal and tangent (so non-unit or slightly non-orthogonal
 * frames are orthonormalised, and degenerate ones take tbn_frame's fallback).
 * Each component is within 4e-6 of that expression evaluated exactly: the
 * loop runs in float (SSE2, or AVX2 where the CPU has it) and hands the
 * vertices float cannot do that well (tiny, huge or nearly parallel vectors)
 * to a double-precision path.
 *   light[3] == 0: a directional light, L = (light[0], light[1], light[2]),
 *     the direction toward the light (the same for every vertex);
 *   light[3] != 0: a point light at (light[0], light[1], light[2]) / light[3]
 *     (rounded to float), L = that point - position.
 * View vectors are the same computation with the eye as a point light:
 * light = { eye[0], eye[1], eye[2], 1 } gives the unit vector toward the eye.
 * A vertex at the light's position, or one whose L is not finite (a NaN or
 * Inf position), gets (0, 0, 1): every output is a finite unit vector.
 * Uses mesh positions (point lights only), normals and vertex_count; texcoords,
 * indices and index_count are ignored (neither read nor checked), so any
 * vertex count is accepted.
 *   tangents: vertex_count * 4 floats, packed, as tbn_vertex_tangents writes.
 *   out: vertex_count * 3 floats, packed.
 * Returns TBN_E_NULL when mesh, normals, positions (point light), tangents,
 * light or out is NULL; TBN_E_RANGE for a bad stride or an array span that
 * overflows, or when a light component is NaN or Inf or a point light's
 * position overflows float; TBN_E_DEGENERATE for a directional light of zero
 * length. vertex_count 0 is valid and writes nothing. Reentrant. */
tbn_status tbn_light_to_tangent(const tbn_mesh *mesh, const float *tangents, const float light[4],
                                float *out);

/* Bump mapping in a given frame: out = normalize(N + bu T + bv B). T and B are
 * used as given (unit T and B give bu, bv the meaning of slopes along them).
 * Works in double precision, so finite input never overflows. When the
 * perturbed vector is zero or not finite (a NaN or Inf anywhere), out is N
 * normalised, and when N is also zero or not finite, out is (0, 0, 1): out is
 * always a finite unit vector. */
void tbn_bump_perturb(const float n[3], const float t[3], const float b[3], float bu, float bv,
                      float out[3]);

/* Blinn's bump-mapped normal (Blinn 1978, "Simulation of Wrinkled
 * Surfaces"): for a surface P(u, v) with partial derivatives pu = dP/du and
 * pv = dP/dv, displaced along its unit normal by a bump function F(u, v) with
 * partial derivatives fu, fv,
 *     out = normalize(N + (fu (N x pv) - fv (N x pu)) / |N|),  N = pu x pv.
 * It is the normal of P + F N/|N| to first order in F: the terms Blinn drops
 * (F times the change of the normal) are parallel to N to first order, so the
 * direction is off by O(F^2) only. Works in double precision. When pu x pv is
 * zero or not finite, out is (0, 0, 1); when the perturbed vector is zero or
 * not finite, out is N normalised. out is always a finite unit vector. */
void tbn_bump_blinn(const float pu[3], const float pv[3], float fu, float fv, float out[3]);

/* Moves a point along its normal by a height, as Blender's Displace modifier
 * does: out = p + scale (h - midlevel) N/|N|. midlevel is the height that
 * stays in place (0.5 is the usual default for [0, 1] maps, 0 for signed
 * ones). Float arithmetic, d = scale (h - midlevel), out = p + (d / |n|) n;
 * when |n|^2 is outside [1e-30, 1e30] or |d| > 1e20 the same formula runs in
 * double precision instead, so finite input never overflows in the middle (a
 * result beyond float range becomes +-Inf). When n is zero or not finite, or
 * d is not finite even in double (NaN or Inf h, scale or midlevel), out = p.
 * NaN or Inf in p carry through. */
void tbn_displace(const float p[3], const float n[3], float h, float scale, float midlevel, float out[3]);

/* Bilinear sample of a height map at texture coordinate (u, v): texel (i, j)
 * has its centre at ((i + 0.5) / width, (j + 0.5) / height), the four texels
 * around (u width - 0.5, v height - 0.5) are brought into the image by
 * wrap_u and wrap_v (clamp, repeat or mirror, as tbn_wrap says) and blended.
 * R8 and R16 texels read as value / 255 and value / 65535, R32F texels as
 * stored (a NaN or Inf texel propagates into the samples whose 2x2 footprint
 * holds it).
 * Returns 0 for an invalid image (NULL image or pixels, zero size, bad row
 * stride or overflowing span, a format other than R8, R16 or R32F) or a wrap
 * value out of range. A NaN coordinate is taken as 0. Coordinates are clamped
 * to +-2^40 texels before they are turned into indices, so +-Inf and huge
 * values are safe: in clamp mode they give the edge texel, in repeat and
 * mirror the texel the wrap gives for +-2^40. Works in double precision. */
float tbn_sample_bilinear(const tbn_image *image, float u, float v, tbn_wrap wrap_u, tbn_wrap wrap_v);

/* Displaces every vertex along its normal by the height map sampled at its
 * texture coordinate: out_positions[i] = tbn_displace(position, normal,
 * tbn_sample_bilinear(height, u, v, wrap_u, wrap_v), scale, midlevel), with
 * the same fallbacks (a zero or non-finite normal, or a NaN height, leaves the
 * vertex where it is). The scalar path matches that expression exactly; the
 * AVX2 path blends the four texels in float, which moves a vertex by at most
 * 4 float ulps of the map's largest value times |scale| more (about 5e-7
 * |scale| for R8 and R16 maps). Uses positions, normals, texcoords and vertex_count;
 * indices and index_count are ignored (neither read nor checked).
 *   out_positions: vertex_count * 3 floats, packed. It may be
 *   mesh->positions itself when positions are packed (stride 0 or 12), to
 *   displace in place; no other overlap with the inputs is allowed.
 * Returns TBN_E_NULL when mesh, an attribute, height, height->pixels or
 * out_positions is NULL; TBN_E_FORMAT when height is not R8, R16 or R32F (or
 * not a tbn_format); TBN_E_RANGE for a bad stride, image size or row stride,
 * an overflowing span, a wrap out of range, or a NaN or Inf scale or midlevel.
 * Everything is checked before anything is written. Reentrant. */
tbn_status tbn_displace_mesh(const tbn_mesh *mesh, const tbn_image *height, float scale, float midlevel,
                             tbn_wrap wrap_u, tbn_wrap wrap_v, float *out_positions);

/* ======================================================================
 * 8. Surfaces, texel maps and normal-map spaces
 * ====================================================================== */

/* How a renderer rebuilds the tangent frame between vertices, from the
 * interpolated vertex normal N and tangent T (xyz, w). The three values are
 * the conventions in use; a normal map only shades as baked when the baker
 * and the renderer agree on one. */
typedef enum tbn_pixel_frame {
    TBN_PIXEL_MIKK = 0,      /* MikkTSpace's pixel shader: N and T (xyz and w) interpolated and left unnormalised,
                                B = w (N x T), n = normalize(x T + y B + z N) */
    TBN_PIXEL_ORTHONORMAL,   /* N and T normalised after interpolation, T made orthogonal to N (Gram-Schmidt),
                                B = sign(w) (N x T): an orthonormal frame (engines that normalise per fragment) */
    TBN_PIXEL_VERTEX_BITANGENT /* B = w (N x T) computed at each vertex and interpolated like N and T, all three
                                left unnormalised (xyz of T and N as given): engines that build the bitangent in the
                                vertex shader (xNormal's and Unity's built-in convention, Filament, O3DE) */
} tbn_pixel_frame;

/* A mesh as a renderer shades it: the mesh, its tangents and the pixel frame.
 *   mesh: positions (for tbn_surface_point), normals and indices; texcoords
 *     are not read by the functions that take a surface.
 *   tangents: 4 floats each, xyz then w, tangents_stride bytes apart (0 =
 *     packed, 16); one per vertex (tangents_per_corner = 0, as
 *     tbn_vertex_tangents writes them: vertex_count of them) or one per
 *     triangle corner (tangents_per_corner = 1, as tbn_mikk_tangents writes
 *     them: index_count of them, or vertex_count when indices is NULL).
 *   pixel_frame: the frame the renderer rebuilds (tbn_pixel_frame). */
typedef struct tbn_surface {
    tbn_mesh        mesh;
    const float    *tangents;
    size_t          tangents_stride;
    int             tangents_per_corner;
    tbn_pixel_frame pixel_frame;
} tbn_surface;

/* The surface at barycentric (b1, b2) of one triangle, corner 0 weighing
 * 1 - b1 - b2, corner 1 b1 and corner 2 b2: the interpolated position, and
 * the frame rows T (frame[0..2]), B (frame[3..5]) and N (frame[6..8]) exactly
 * as pixel_frame rebuilds them in a shader:
 *   TBN_PIXEL_MIKK: N = sum of the corners' weighted normals, T the same of
 *     their tangents' xyz, w of their w; B = w (N x T). Nothing normalised.
 *   TBN_PIXEL_ORTHONORMAL: tbn_frame of the interpolated N and T (xyz, w):
 *     unit rows, B = sign(w) (N x T) with w < 0 giving -1 and anything else
 *     +1, and tbn_frame's fallbacks (a zero normal gives (0, 0, 1), a tangent
 *     with no direction off N the basis of Duff et al. 2017).
 *   TBN_PIXEL_VERTEX_BITANGENT: B_k = w_k (N_k x T_k) at each corner k, then
 *     N, T and B interpolated. Nothing normalised.
 * The sums, cross products and weights are evaluated in double precision and
 * rounded to float once, so each row is the correctly rounded value of the
 * shader's expression on the stored floats. When a row of the MikkTSpace or
 * vertex-bitangent frame is not finite in float (a NaN or Inf input, or a
 * value beyond float range), the frame is the TBN_PIXEL_ORTHONORMAL one of
 * the same interpolated N and T (scaled into range first), so finite input
 * always gives a finite frame. Finite b1 and b2 outside [0, 1] extrapolate.
 * Uses the mesh's positions, normals and indices; texcoords are ignored.
 * Only the triangle's own three indices are read.
 * Returns TBN_E_NULL when surface, positions, normals, tangents, position or
 * frame is NULL; TBN_E_RANGE for a bad stride or an overflowing array span,
 * a corner count that is not a multiple of 3, a triangle at or past the
 * triangle count, an index of that triangle at or past vertex_count,
 * tangents_per_corner other than 0 or 1, pixel_frame out of range, or a NaN
 * or Inf b1 or b2. Writes nothing on failure. Reentrant. */
tbn_status tbn_surface_point(const tbn_surface *surface, uint32_t triangle, float b1, float b2,
                             float position[3], float frame[9]);

/* The triangle index of a texel no triangle covers. */
#define TBN_NO_TRIANGLE UINT32_MAX
/* The largest width and height a texel map may have (2^20): the coverage
 * test is exact integer arithmetic on a sub-texel grid, which fits in 64 bits
 * up to this size. */
#define TBN_TEXEL_MAP_MAX_SIZE 1048576u

/* One texel of a texel map: the triangle whose UV footprint holds the
 * texel's centre, and the barycentric weights of its corners 1 and 2 there
 * (corner 0 weighs 1 - b1 - b2), ready for tbn_surface_point. */
typedef struct tbn_texel {
    uint32_t triangle; /* TBN_NO_TRIANGLE when no triangle covers the centre */
    float    b1, b2;
} tbn_texel;

/* Rasterises a mesh's UV layout: rows [row_begin, row_end) of a width x
 * height texel map, texels[r * width + c] for row r and column c, whose
 * centre is ((c + 0.5) / width, (r + 0.5) / height) in UV (v = 0 is row 0).
 * Threads may fill disjoint row ranges of one map at once.
 * Coverage rules, so that the result is the same on every machine:
 *   - UVs are snapped to a grid of 1/256 texel (round to nearest, halves away
 *     from zero), as GPUs do, and the edge functions are evaluated exactly in
 *     64-bit integers on the snapped corners: a centre exactly on an edge
 *     cannot fall between two triangles through rounding.
 *   - A centre on an edge belongs to the triangle on one side of it only, by
 *     the top-left rule (in texel space, with rows growing downwards: a
 *     horizontal edge above the interior, and edges on its left). A
 *     watertight UV layout (triangles meeting along whole edges with the same
 *     UVs) therefore covers each centre inside it exactly once, whichever way
 *     its triangles wind; mirrored islands are covered like the others.
 *   - Where triangles overlap, the lowest triangle index wins.
 *   - Triangles with a NaN or Inf UV, or whose UV triangle has zero area
 *     (before or after snapping), cover nothing.
 *   - UVs outside [0, 1] are clipped, not wrapped: a triangle reaching past
 *     the map covers the texels it overlaps. Corners farther than 2^21
 *     texels from the map are first clipped against a box of that size
 *     (in double precision), which the map lies well inside.
 * b1 and b2 are the barycentrics of the centre in the triangle's float UVs
 * (computed in double precision and rounded): 1 - b1 - b2, b1 and b2 weigh
 * the corners' UVs into the centre's. They are clamped into the triangle
 * (b1, b2 >= 0, b1 + b2 <= 1): a centre within 1/256 texel of an edge, which
 * the snapping may put a hair outside the float triangle, or a centre covered
 * by a triangle whose clipped far corner moved its edges, gets the weights of
 * a point of the triangle.
 * Reads the mesh's texcoords and indices only (positions and normals are
 * ignored); allocates nothing, reads every index once to check it.
 *   texels: the whole map's array (width * height texels); only rows
 *   [row_begin, row_end) are written, every texel of them.
 * Returns TBN_E_NULL when mesh, texcoords or texels is NULL; TBN_E_RANGE for
 * a bad stride or span, an index out of range, a corner count that is not a
 * multiple of 3, a zero width or height or one above TBN_TEXEL_MAP_MAX_SIZE,
 * a map whose byte size overflows, or row_begin > row_end or row_end > height
 * (an empty row range is valid and writes nothing). Reentrant. */
tbn_status tbn_texel_map(const tbn_mesh *mesh, uint32_t width, uint32_t height,
                         uint32_t row_begin, uint32_t row_end, tbn_texel *texels);

/* The exact number of scratch bytes tbn_texel_dilate needs for a width x
 * height map: 8 * width * height + 64 (per texel the index of its nearest
 * covered texel and one slot of the search queue, plus room to align).
 * Returns 0 when width or height is 0 or the map has 2^32 - 1 texels or more. */
size_t tbn_texel_dilate_scratch_size(uint32_t width, uint32_t height);

/* Edge padding of a whole texel map, in place: every empty texel (triangle
 * TBN_NO_TRIANGLE) within radius texels, in Chebyshev distance (the larger of
 * the column and row distances), of a covered one takes the triangle of its
 * nearest covered texel by that distance, and the barycentrics of the point
 * of that triangle's UV footprint nearest (in UV, Euclidean) to its own
 * centre, so that every weight is in [0, 1]. Texels farther away stay empty;
 * covered texels are not changed.
 * A breadth-first search from the covered texels, ring by ring, so the time
 * is linear in the map's size whatever the radius. Ties are broken the same
 * way on every machine: among the covered texels at the least Chebyshev
 * distance that the search offers an empty texel (those of its neighbours one
 * ring nearer), the one nearest in Euclidean texel distance wins, then the
 * lowest texel index (r * width + c).
 * A covered texel's triangle must be one of the mesh's; a triangle with NaN
 * or Inf UVs pads with corner 0 (b1 = b2 = 0), a zero-area one with the
 * nearest point of its longest edge.
 *   scratch: tbn_texel_dilate_scratch_size(width, height) bytes, any alignment.
 * Returns TBN_E_NULL when mesh, texcoords or texels is NULL; TBN_E_SCRATCH
 * when scratch is NULL or scratch_size is smaller than asked (also for radius
 * 0, which then writes nothing);
 * TBN_E_RANGE for a bad stride, span or index, a zero width or height, a map
 * of 2^32 - 1 texels or more, or a texel whose triangle is neither
 * TBN_NO_TRIANGLE nor below the mesh's triangle count. Everything is checked
 * before anything is written. Reentrant. */
tbn_status tbn_texel_dilate(const tbn_mesh *mesh, tbn_texel *texels, uint32_t width, uint32_t height,
                            uint32_t radius, void *scratch, size_t scratch_size);

/* Object-space normal map to tangent-space normal map, through the surface's
 * pixel frame at each texel of a texel map (tbn_surface_point's frame at the
 * texel's triangle and barycentrics). Rows [row_begin, row_end); only texels
 * with a triangle are written, the others are left as they are.
 * The tangent-space vector is the exact inverse of the pixel frame: (x, y, z)
 * solves x T + y B + z N = n (Cramer's rule in double precision), then is
 * normalised, so that the shader's normalize(x T + y B + z N) gives n back
 * for every pixel frame; for TBN_PIXEL_MIKK and TBN_PIXEL_VERTEX_BITANGENT
 * this is not the transpose [T; B; N] n, which is right only for an
 * orthonormal frame. A frame that is singular or nearly so (|T . (B x N)| <=
 * 2^-20 |T| |B| |N|) is replaced, in both directions, by the
 * TBN_PIXEL_ORTHONORMAL frame of the same N and T, whose inverse is its
 * transpose. A texel whose decoded n is zero or not finite gets (0, 0, 1).
 *   object_map: RGB8, RGBA8, RGB16, RGBA16 (n stored as 0.5 n + 0.5, read as
 *     2 c / max - 1) or RGB32F (n as stored); no green convention.
 *   tangent_map: RG8, RG16, RGB8, RGBA8, RGB16, RGBA16 (unorm as above; the
 *     two-channel formats keep x and y, and their readers rebuild
 *     z = sqrt(1 - x^2 - y^2), so a vector with z < 0 does not survive them)
 *     or RGB32F (the unit vector). RGBA outputs get an opaque alpha.
 *   green: the tangent map's convention: TBN_GREEN_UP stores -y (a tangent
 *     vector's +y is +B, which points toward increasing rows),
 *     TBN_GREEN_DOWN stores y.
 *   texels: the texel map, with the images' width and height.
 * Both images must have the same width and height and must not overlap.
 * Returns TBN_E_NULL when an argument, an image's pixels, the mesh's normals
 * or the tangents is NULL; TBN_E_FORMAT for an image format the role does not
 * take (an R format anywhere, a two-channel object map); TBN_E_RANGE for
 * everything tbn_surface_point checks but the triangle and position, a green
 * out of range, images of different sizes, overlapping images, a bad row
 * stride, row_begin > row_end or row_end > height, or a texel in the rows
 * whose triangle is neither TBN_NO_TRIANGLE nor below the triangle count, or
 * whose b1 or b2 is NaN or Inf. Everything is checked before anything is
 * written. Reentrant; positions and texcoords are not read. */
tbn_status tbn_object_to_tangent_map(const tbn_surface *surface, const tbn_texel *texels,
                                     const tbn_image *object_map, tbn_green green, tbn_image *tangent_map,
                                     uint32_t row_begin, uint32_t row_end);

/* The inverse of tbn_object_to_tangent_map: each texel with a triangle gets
 * n = normalize(x T + y B + z N) (in double precision) from its tangent-space
 * vector (x, y, z), decoded by the green convention (TBN_GREEN_UP texels
 * have y negated) and, for RG8 and RG16, with z = sqrt(max(0, 1 - x^2 -
 * y^2)) rebuilt. The frame, its singular fallback and the formats are those
 * of tbn_object_to_tangent_map (here tangent_map is read and object_map
 * written); a zero or non-finite tangent vector reads as (0, 0, 1), and a sum
 * that is zero gives N normalised (then (0, 0, 1)). Returns as
 * tbn_object_to_tangent_map does. */
tbn_status tbn_tangent_to_object_map(const tbn_surface *surface, const tbn_texel *texels,
                                     const tbn_image *tangent_map, tbn_green green, tbn_image *object_map,
                                     uint32_t row_begin, uint32_t row_end);

/* ======================================================================
 * 9. Ray casting
 * ====================================================================== */

/* The bytes tbn_bvh_build needs for a mesh's BVH: at most 199 + 168 n for n
 * triangles (a header, alignment padding, 40 bytes for each triangle's
 * corners and index, a tail, and up to n - 1 nodes of 128 bytes, or 1 for a
 * single triangle). Depends only on the triangle count (index_count / 3, or
 * vertex_count / 3 without indices); nothing is read through the
 * pointers. Returns 0 when mesh is NULL, the mesh has more than 2^31 - 1
 * triangles, or the size overflows size_t. */
size_t tbn_bvh_size(const tbn_mesh *mesh);

/* Builds a bounding volume hierarchy over a mesh's triangles in the caller's
 * memory, for tbn_bvh_raycast. The BVH holds its own copy of every corner
 * (the float positions bit for bit) and of the triangle indices, so the mesh
 * may be freed or changed afterwards. Allocates nothing.
 * A 4-wide tree (each node holds the boxes of up to 4 children side by
 * side) built top-down by binary splits: by the surface area heuristic
 * over up to 16 bins of triangle centroids along the widest axis of their
 * bounds, the largest child split first until a node has 4 children; leaves
 * of at most 16 triangles. A range SAH cannot split, and every range below
 * 64 binary splits, is split at the middle of its triangle range, so the
 * depth is at most 98 and the build time O(n log n) for any input. The
 * result depends only on the triangles (the same bytes for the same mesh on
 * every run and every instruction set).
 * Triangles with a NaN or Inf coordinate are left out (no ray hits them);
 * zero-area triangles are kept and never hit.
 * Uses the mesh's positions and indices; normals and texcoords are ignored.
 *   bvh: at least tbn_bvh_size(mesh) bytes, any alignment; it must not
 *     overlap the mesh's arrays. The built BVH may be copied (memcpy) to
 *     memory whose address has the same remainder modulo 4 and used there.
 * Returns TBN_E_NULL when mesh, positions or bvh is NULL; TBN_E_RANGE for a
 * bad stride or span, a corner count that is not a multiple of 3, an index
 * at or past vertex_count, a mesh tbn_bvh_size refuses, or bvh_size smaller
 * than tbn_bvh_size(mesh). Everything is checked before anything is
 * written. Reentrant: builds of different BVHs may run at once. */
tbn_status tbn_bvh_build(const tbn_mesh *mesh, void *bvh, size_t bvh_size);

/* A ray's hit: the triangle's index in the mesh the BVH was built from, the
 * ray parameter t, and the barycentric weights of the triangle's corners 1
 * and 2 at the hit (corner 0 weighs 1 - b1 - b2), ready for
 * tbn_surface_point. */
typedef struct tbn_hit {
    uint32_t triangle;
    float    t, b1, b2;
} tbn_hit;

/* The nearest hit of the ray origin + t * direction with t in
 * [t_min, t_max], on either face of a triangle. Returns 1 and writes *hit on
 * a hit, 0 on a miss (hit untouched).
 * The ray-triangle test is watertight (Woop, Benthin and Wald, "Watertight
 * Ray/Triangle Intersection", JCGT 2013), evaluated in double precision on
 * the float corners: a ray through an edge or a vertex shared by triangles
 * of a closed mesh hits at least one of them, and no triangle's size (huge or
 * tiny, any finite float) makes it overflow. Points on a triangle's edges
 * and corners count as on it; a ray in a triangle's plane does not hit it.
 * t is the hit's parameter rounded to float (direction need not be unit, t
 * is in its units); the range test and the choice of the nearest use that
 * float t, and between triangles at the same t the lowest index wins, so the
 * answer is that of testing every triangle in turn. A hit counts only where
 * its float t lies in the ray's slab interval through the triangle's
 * bounding box, each end widened by 2^-20 of its magnitude: this rejects the
 * meaningless hits that rounding can give a triangle far smaller than its
 * distance from the origin, and changes nothing else. b1 and b2 are rounded
 * to float and lie in [0, 1] up to rounding.
 * A miss, not an error: a NaN or Inf component of origin or direction, a
 * zero direction, a NaN t_min or t_max, t_min > t_max, and a hit whose t
 * rounds to Inf. t_min may be negative or -Inf and t_max Inf.
 * Also 0, writing nothing, when bvh, origin, direction or hit is NULL or bvh
 * does not hold a BVH that tbn_bvh_build built (checked by its header): a
 * caller that tests the result for truth never reads an unwritten hit.
 * Reentrant and read-only on bvh: any number of threads may cast rays into
 * one BVH at once. */
int tbn_bvh_raycast(const void *bvh, const float origin[3], const float direction[3],
                    float t_min, float t_max, tbn_hit *hit);

/* ======================================================================
 * 10. Normal-map mip levels and blending
 * ====================================================================== */

/* One mip level of a normal map: out is max(1, floor(w / 2)) x max(1,
 * floor(h / 2)) for an in of w x h, and each output texel is the normalised
 * mean of the decoded input texels under its footprint. The filter is an exact
 * box by overlap: output texel o of an axis of n texels halved to m covers
 * input [o n / m, (o + 1) n / m), and each input texel weighs the length it
 * shares with that interval, so an even axis weighs 2 texels equally, a
 * 5-texel axis gives weights 1, 1, 1/2 and 1/2, 1, 1, and a 1-texel axis stays
 * 1 texel (1 x N and N x 1 images halve along the other axis only).
 * Averaging the vectors rather than the colours keeps distant surfaces from
 * darkening; the mean's length before normalisation, |mean| in [0, 1] for
 * unit inputs, is Toksvig's factor (1 where the texels agree, smaller where
 * they diverge), for gloss and roughness maps.
 *   in: a normal map in any normal format (RG8, RG16, RGB8, RGBA8, RGB16,
 *     RGBA16, RGB32F), decoded as tbn_object_to_tangent_map reads texels:
 *     unorm channels as 2 c / max - 1 (colour = 0.5 n + 0.5), the two-channel
 *     formats with z = sqrt(max(0, 1 - x^2 - y^2)) rebuilt per texel, RGB32F
 *     as stored (an RGB32F texel with a NaN or infinite component counts as
 *     the zero vector). Texels are averaged as decoded, not renormalised
 *     first. Alpha is ignored.
 *   out: any normal format (it may differ from in's), of the size above;
 *     unit vectors stored as tbn_height_to_normal stores them (unorm
 *     round((0.5 n + 0.5) max), halves up, alpha opaque; x and y for RG8 and
 *     RG16; floats for RGB32F).
 *   lengths: NULL, or an image of out's size receiving |mean| per texel:
 *     R32F as is; R8 and R16 as round(min(|mean|, 1) max).
 * A footprint whose mean is the zero vector (texels that cancel) gives +Z,
 * (0, 0, 1), and length 0. No green convention is needed: averaging
 * commutes with flipping y. The mean is accumulated in double (exact for
 * integer codes) and its length and direction are computed in double, except
 * for RGB8 and RGBA8 inputs of even width and height, whose 2 x 2 sums of
 * 8-bit codes take them in float (within 1e-6 of the double result). RGBA8
 * to RGBA8 of even sizes without lengths runs SIMD kernels that write the
 * same bytes as the scalar code on every instruction set.
 * Returns TBN_E_NULL when in, out or their pixels (or lengths' pixels) are
 * NULL; TBN_E_FORMAT for a one-channel in or out, a lengths format other
 * than R8, R16 and R32F, or an unknown format; TBN_E_RANGE for a zero size, a
 * row stride below a row or a span that overflows (as tbn_image says), an out
 * or lengths of the wrong size, or images whose pixel spans overlap. Nothing
 * is written unless the call returns TBN_OK. Pixels may have any alignment.
 * No allocation, no global state; thread-safe. */
tbn_status tbn_normal_mip(const tbn_image *in, tbn_image *out, tbn_image *lengths);

/* How a detail normal map is laid over a base map (Barre-Brisebois and Hill,
 * "Blending in Detail", 2012). b is the base texel's vector and d the
 * detail's, both tangent-space vectors in one green convention. */
typedef enum tbn_blend {
    TBN_BLEND_RNM = 0,   /* reoriented normal mapping: t = b + (0, 0, 1), u = (-d.x, -d.y, d.z),
                            out = normalize(t (t . u) / t.z - u): d rotated as (0, 0, 1) to b is */
    TBN_BLEND_UDN,       /* normalize(b.x + d.x, b.y + d.y, b.z): "unreal derivative normal" */
    TBN_BLEND_WHITEOUT,  /* normalize(b.x + d.x, b.y + d.y, b.z * d.z) */
    TBN_BLEND_LINEAR     /* normalize(b + d) */
} tbn_blend;

/* Blends one base vector with one detail vector by mode, computing in double
 * and rounding the unit result to float. The inputs are used as given (the
 * formulas assume unit vectors; they are not normalised first). When the
 * formula's vector is zero or not finite (a NaN or infinite input, RNM with
 * b.z = -1) out is (0, 0, 1). out may overlap base or detail. Does nothing
 * when a pointer is NULL or mode is not a tbn_blend. Every mode commutes with
 * negating y in both inputs, so the green convention does not matter as long
 * as both share it. Any alignment; thread-safe. */
void tbn_blend_normal(tbn_blend mode, const float base[3], const float detail[3], float out[3]);

/* tbn_blend_normal texel by texel: out's texel is the blend of base's and
 * detail's, decoded and stored as tbn_normal_mip decodes and stores texels
 * (any normal format for each of the three images, which may differ; a
 * non-finite RGB32F input texel gives (0, 0, 1)). base and detail may be the
 * same image or overlap each other. When both are RGB8 or RGBA8 the blend is
 * computed in float (within 1e-6 of the double result), and RGBA8 base,
 * detail and out run SIMD kernels that write the same bytes as the scalar
 * code.
 * Returns TBN_E_NULL when an image or its pixels is NULL; TBN_E_FORMAT for a
 * one-channel or unknown format; TBN_E_RANGE for mode out of range, images of
 * different sizes, a bad size or row stride (as tbn_image says), or an out
 * whose pixel span overlaps base's or detail's. Nothing is written unless the
 * call returns TBN_OK. No allocation; thread-safe. */
tbn_status tbn_blend_normal_maps(tbn_blend mode, const tbn_image *base, const tbn_image *detail, tbn_image *out);

/* ======================================================================
 * 11. Baking from a detailed mesh
 * ====================================================================== */

/* The largest supersample tbn_bake_rows takes: 16 x 16 = 256 rays a texel. */
#define TBN_BAKE_MAX_SUPERSAMPLE 16u

/* How tbn_bake_rows searches the detailed mesh and what it stores.
 * Defaults (tbn_bake_options_default): 0, 0, 1, TBN_GREEN_UP, NULL, 0, 1.
 *   max_front: how far outside the low surface the search starts, along the
 *     ray direction, in position units; 0 asks for the default, 1% of the
 *     diagonal of the detailed mesh's bounding box (of its triangles with
 *     finite corners, as the BVH holds them).
 *   max_rear: how far inside the low surface the search goes; 0 asks for the
 *     same default.
 *   smooth: 1 stores the detailed mesh's vertex normals interpolated at the
 *     hit (normalised); 0 its face normal there (the winding's normal,
 *     (p1 - p0) x (p2 - p0) normalised).
 *   green: the green convention of the tangent-space output (tbn_green).
 *   ray_normals: NULL casts rays along the low surface's interpolated unit
 *     normal. Otherwise one normal a vertex of the low mesh (3 floats,
 *     ray_normals_stride bytes apart, 0 = packed) interpolated and normalised
 *     for the ray direction only, for example tbn_average_normals' smoothed
 *     cage, so that hard edges and UV seams, whose split normals leave gaps
 *     between the faces' rays, are searched without gaps; the frame, the
 *     miss value and the displacement's axis stay the surface's own normal.
 *   supersample: n casts n x n rays a texel, one at each centre of an n x n
 *     grid over the texel ((i + 0.5) / n texels from its corner in each
 *     axis), every one evaluated on the texel's triangle with barycentrics
 *     extrapolated past its edges (through the triangle's UVs), and averages
 *     them: the tangent-space and object-space vectors summed and
 *     normalised, the displacements' mean. 1 casts the centre ray alone (the
 *     texel map's barycentrics, no UV is read). */
typedef struct tbn_bake_options {
    float        max_front;
    float        max_rear;
    int          smooth;
    tbn_green    green;
    const float *ray_normals;
    size_t       ray_normals_stride;
    uint32_t     supersample;
} tbn_bake_options;

/* Fills options with the defaults above. Does nothing when options is NULL. */
void tbn_bake_options_default(tbn_bake_options *options);

/* The bytes of scratch tbn_average_normals needs for vertex_count vertices:
 * a hash table of positions and a double sum a vertex, at most 44 bytes a
 * vertex plus 14. 0 when the size overflows size_t or vertex_count is 0 or
 * above 2^32 - 2. */
size_t tbn_average_normals_scratch_size(size_t vertex_count);

/* The smoothed cage of a mesh: per vertex, the normalised sum of the normals
 * of every vertex whose position is bitwise equal to its own (itself
 * included), so vertices split at hard edges or UV seams get one shared
 * direction. Linear time (a hash of the positions' bits). The sum is in
 * double; a normal with a NaN or Inf component is left out of every sum; a
 * sum that is zero (normals that cancel, or none finite) gives the vertex's
 * own normal normalised, or (0, 0, 1) when that is zero or not finite.
 * Positions are compared as bits: -0 and +0 differ, and NaNs group only with
 * the same bits.
 *   mesh: positions and normals over vertex_count vertices; indices and
 *     texcoords are not read.
 *   out_normals: 3 floats a vertex, packed; it must not overlap the mesh's
 *     arrays or scratch.
 * Returns TBN_E_NULL when mesh, positions, normals or out_normals is NULL;
 * TBN_E_RANGE for a bad stride or span, or a vertex_count that
 * tbn_average_normals_scratch_size refuses; TBN_E_SCRATCH when scratch is
 * NULL or smaller than that size. Writes nothing on failure. Reentrant. */
tbn_status tbn_average_normals(const tbn_mesh *mesh, float *out_normals, void *scratch, size_t scratch_size);

/* Bakes the detailed mesh high into rows [row_begin, row_end) of the low
 * surface's maps. For every texel of those rows with a triangle, and each of
 * its supersample rays: P and N^ are the low surface's position and unit
 * interpolated vertex normal at the ray's barycentrics, D the ray direction
 * (N^, or the interpolated ray_normals), and the ray starts at
 * P + max_front D toward -D over t in [0, max_front + max_rear]
 * (tbn_bvh_raycast: the first hit, either face). What the hit gives:
 *   tangent_normals: the detailed normal n in the low surface's tangent
 *     space through the exact inverse of its pixel frame at the ray's
 *     barycentrics: (x, y, z) solving x T + y B + z N = n, normalised, as
 *     tbn_object_to_tangent_map solves it (with its singular-frame
 *     fallback), so that the renderer's normalize(x T + y B + z N) gives n
 *     back; stored by green.
 *   object_normals: n itself.
 *   displacement: R32F, the signed distance (P_hit - P) . N^, positive
 *     outside, so that tbn_displace with scale 1 and midlevel 0 moves the
 *     low surface onto the detailed one.
 * A ray that misses gives the low surface's own normal there ((0, 0, 1) in
 * tangent space, N^ in object space) and displacement 0; so does a hit on a
 * triangle of high whose indices are at or past its vertex_count, or whose
 * normal cannot be normalised. *misses (may be NULL) receives the number of
 * texels in the rows at least one of whose rays missed. A texel whose N^ is
 * zero or not finite (a NaN input) casts no ray and counts as missed, with
 * (0, 0, 1) in both spaces.
 *   low: the surface the maps belong to (positions, normals, tangents and
 *     pixel frame; texcoords only when supersample > 1).
 *   texels: its texel map (tbn_texel_map, perhaps tbn_texel_dilate), of the
 *     outputs' width and height.
 *   high: the detailed mesh (positions; normals when smooth) and bvh, its
 *     tbn_bvh_build; high must be the mesh the BVH was built from, checked by
 *     its triangle count. high's indices are read only at hits.
 *   tangent_normals: NULL or any normal format (RG8, RG16, RGB8, RGBA8,
 *     RGB16, RGBA16, RGB32F); object_normals: NULL or RGB8, RGBA8, RGB16,
 *     RGBA16, RGB32F; both stored as tbn_object_to_tangent_map stores them.
 *     displacement: NULL or R32F. At least one is given; all given have one
 *     width and height and no two overlap.
 * Only texels with a triangle are written, so rows may be baked in any
 * split, by any number of threads at once into the same images, and give the
 * same bytes as one call.
 * Returns TBN_E_NULL when low, texels, high, bvh or options is NULL, every
 * output is NULL, an image's pixels are NULL, or an attribute the call needs
 * is; TBN_E_FORMAT for an output format its role does not take; TBN_E_RANGE
 * for what tbn_object_to_tangent_map checks of low, texels and the images
 * (the texels' corner indices included), a bvh that holds no BVH or was
 * built from a mesh with another triangle count, a bad high mesh (stride,
 * span, corner count), a max_front or max_rear that is negative or not
 * finite, smooth other than 0 and 1, green out of range, a bad
 * ray_normals_stride or span, or supersample 0 or above
 * TBN_BAKE_MAX_SUPERSAMPLE. Everything is checked before anything is
 * written. Allocates nothing; reentrant. */
tbn_status tbn_bake_rows(const tbn_surface *low, const tbn_texel *texels, const tbn_mesh *high, const void *bvh,
                         const tbn_bake_options *options, tbn_image *tangent_normals, tbn_image *object_normals,
                         tbn_image *displacement, uint32_t row_begin, uint32_t row_end, size_t *misses);

/* tbn_bake_rows that also records where rays missed: miss_map (NULL, R8 or
 * R32F, of the outputs' size, overlapping none of them) receives, at each
 * texel with a triangle, the fraction of its rays that missed (R8 as
 * round(255 f)). It also counts as an output: it alone may be given. */
tbn_status tbn_bake_rows_with_misses(const tbn_surface *low, const tbn_texel *texels, const tbn_mesh *high,
                                     const void *bvh, const tbn_bake_options *options, tbn_image *tangent_normals,
                                     tbn_image *object_normals, tbn_image *displacement, tbn_image *miss_map,
                                     uint32_t row_begin, uint32_t row_end, size_t *misses);

#ifdef __cplusplus
}
#endif

#endif /* TBN_H */
