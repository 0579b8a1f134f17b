"""Business logic between the API routes and storage/jobs; routes only translate HTTP."""
