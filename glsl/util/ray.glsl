// The view ray of a camera: ray(t) = origin + t * direction. Perspective rays start at the eye;
// orthographic rays start on the eye plane and share the view direction. t is the depth that
// mesh fragments and volume samples share.
uniform vec3 eyeWorld;
uniform vec3 viewDirWorld;
uniform bool orthographic;

float rayDepth(vec3 posWorld) {
    return orthographic ? dot(posWorld - eyeWorld, viewDirWorld) : length(posWorld - eyeWorld);
}

vec3 toEye(vec3 posWorld) {
    return orthographic ? -viewDirWorld : eyeWorld - posWorld;
}
