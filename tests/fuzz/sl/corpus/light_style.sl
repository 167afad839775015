/* Spot light with SH occlusion in the style of thesis listing C.3. */
plugin "shadeop_sh";

float getSHOcclusion(string Filename; float shFilterRadius)
{
    float unoccluded = 0;
    extern normal N;
    extern point Ps;
    normal Nn = normalize(N);
    texture3d(Filename, Ps, Nn, "filterradius", shFilterRadius, "lerp", 1,
              "unoccluded", unoccluded);
    return unoccluded;
}

light light_style(
    float intensity = 1;
    color lightcolor = 1;
    color shadowcolor = 0;
    float width = .5, height = .5, wedge = .1, hedge = .1;
    uniform float doSphericalHarmonics = 1;
    uniform float sphericalHarmonicsMult = 1;
    uniform string shPointCloud = "";
    uniform float shFilterRadius = 0.5;
    float nonspecular = 0;
    float nondiffuse = 0;
    output varying float __nonspecular = 0;
    output varying float __nondiffuse = 0;
    output float __foglight = 1;)
{
    __nonspecular = nonspecular;
    __nondiffuse = nondiffuse;
    point PL = transform("shader", Ps);
    point from = point "shader" (0, 0, 0);
    point _from = transform("shader", from);
    vector axis = normalize(vector "shader" (0, 0, 1));
    uniform float angle;
    uniform float maxradius = 1.4142136 * max(height + hedge, width + wedge);
    angle = atan(maxradius);
    illuminate(from, axis, angle) {
        color lcol = lightcolor;
        float unoccluded = 1;
        if (doSphericalHarmonics != 0)
            unoccluded *= getSHOcclusion(shPointCloud, shFilterRadius) * sphericalHarmonicsMult;
        lcol = mix(shadowcolor, lcol, unoccluded);
        __nonspecular = 1 - unoccluded * (1 - __nonspecular);
        __nondiffuse = 1 - unoccluded * (1 - __nondiffuse);
        Cl = intensity * lcol;
    }
}
