// A student's helper file (included by error_in_included_file.frag), with a mistake in it.
float lambert(vec3 N, vec3 L) {
    return max(dot(N, L), 0.0)
}
