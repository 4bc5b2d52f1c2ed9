# A migu suite as a Kubernetes Indexed Job: one pod per shard, the results on a shared volume,
# then `migu suite merge` (run as a second Job, or by hand) once every index has succeeded.
# The image holds the migu binary and the scenes; the volume claim is yours.
apiVersion: batch/v1
kind: Job
metadata:
  name: migu-suite
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.org/migu:latest
          command: ["/bin/sh", "-c"]
          # JOB_COMPLETION_INDEX is 0-based; shards are 1-based.
          args:
            - >-
              migu suite /scenes --seeds 10
              --shard $((JOB_COMPLETION_INDEX + 1))/8
              --results /results/shard-$((JOB_COMPLETION_INDEX + 1))
          resources:
            requests: { cpu: "1", memory: 4Gi }
            limits: { cpu: "1", memory: 8Gi }
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: migu-results }
---
# The merge, started when the shards are done (kubectl wait --for=condition=complete job/migu-suite).
apiVersion: batch/v1
kind: Job
metadata:
  name: migu-suite-merge
spec:
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.org/migu:latest
          command: ["/bin/sh", "-c", "migu suite merge /results/shard-* --out /results/merged.json --report /results/report.html"]
          volumeMounts:
            - { name: results, mountPath: /results }
      volumes:
        - name: results
          persistentVolumeClaim: { claimName: migu-results }
