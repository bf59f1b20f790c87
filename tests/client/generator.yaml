# openapi-python-client settings of the CI proof (scripts/test.sh): the generated code is
# used as generated, so no formatter runs over it.
post_hooks: []
