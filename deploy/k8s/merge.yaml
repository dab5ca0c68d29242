# Merges the shards of deploy/k8s/shards.yaml into /study/merged/, once that
# Job is complete (Kubernetes has no dependency between Jobs: wait for it,
# `kubectl wait --for=condition=complete job/greyhound-shards`, then apply
# this). Every /study/shard-I/ present is merged; with one missing, the
# merge is still written, its summary.json `complete: false` and `missing`
# naming the shard.
apiVersion: batch/v1
kind: Job
metadata:
  name: greyhound-merge
spec:
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: greyhound-sim:latest
          env:
            - name: SHARDS
              value: "4"
          command: ["sh", "-c"]
          args:
            - >-
              dirs=; i=1;
              while [ "$i" -le "$SHARDS" ]; do
              if [ -d "/study/shard-$i" ]; then dirs="$dirs /study/shard-$i";
              else echo "merge: /study/shard-$i missing" >&2; fi;
              i=$((i + 1)); done;
              exec greyhound-sim merge $dirs --out /study/merged --force
          volumeMounts:
            - name: study
              mountPath: /study
      volumes:
        - name: study
          persistentVolumeClaim:
            claimName: greyhound-study
