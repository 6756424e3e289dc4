description: standing balance for 10 s, no push
