/* shLight: pass 3 of the SH pipeline (thesis appendix C.3). A spot light
 * whose shadow is the relit SH visibility: the "unoccluded" channel of the
 * point cloud (or brick map) of shRelight, filtered over shFilterRadius,
 * mixes between shadowcolor and lightcolor. __nonspecular / __nondiffuse
 * rise where the point is shadowed, so the surface's specular and diffuse
 * terms fade with the shadow.
 */
plugin "shadeop_sh";

float getSHOcclusion(string Filename; float shFilterRadius)
{
    extern normal N;
    extern point Ps;
    float unoccluded = 0;
    normal Nn = normalize(N);
    texture3d(Filename, Ps, Nn, "filterradius", shFilterRadius, "lerp", 1,
              "unoccluded", unoccluded);
    return unoccluded;
}

light shLight(
    /* basic intensity and colour of the light */
    float intensity = 1;
    color lightcolor = 1;
    color shadowcolor = 0;
    float width = .5, height = .5, wedge = .1, hedge = .1;

    /* spherical-harmonics occlusion */
    uniform float doSphericalHarmonics = 1;
    uniform float sphericalHarmonicsMult = 1;
    uniform string shPointCloud = "";
    uniform float shFilterRadius = 0.5;

    /* miscellaneous controls */
    float nonspecular = 0;
    float nondiffuse = 0;
    output varying float __nonspecular = 0;
    output varying float __nondiffuse = 0;
    output float __foglight = 1;)
{
    __nonspecular = nonspecular;
    __nondiffuse = nondiffuse;

    point from = point "shader" (0, 0, 0);
    vector axis = normalize(vector "shader" (0, 0, 1));
    /* the cone that encloses the light's width x height window plus edges */
    uniform float maxradius = 1.4142136 * max(height + hedge, width + wedge);
    uniform float angle = atan(maxradius);

    illuminate(from, axis, angle) {
        color lcol = lightcolor;
        float unoccluded = 1;
        if (doSphericalHarmonics != 0 && shPointCloud != "")
            unoccluded *= getSHOcclusion(shPointCloud, shFilterRadius) * sphericalHarmonicsMult;
        lcol = mix(shadowcolor, lcol, unoccluded);
        __nonspecular = 1 - unoccluded * (1 - __nonspecular);
        __nondiffuse = 1 - unoccluded * (1 - __nondiffuse);
        Cl = intensity * lcol;
    }
}
