# The same labelling as a Kubernetes Indexed Job (documented, not tested here): one pod per shard,
# JOB_COMPLETION_INDEX as the shard, a shared volume for the world and the labels. Run the merge when it
# has completed: kubectl wait --for=condition=complete job/mpao-label, then a pod running
# `mpao label merge --out /data/labels`.
apiVersion: batch/v1
kind: Job
metadata:
  name: mpao-label
spec:
  completions: 16
  parallelism: 16
  completionMode: Indexed
  backoffLimitPerIndex: 3       # a failed or evicted shard is retried; reruns skip what is done
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: label
          image: mpao:latest     # an image with the mpao binary on its PATH
          command: ["sh", "-c"]
          args:
            - mpao label --world /data/world --out /data/labels --shard "$JOB_COMPLETION_INDEX/16" --threads 2
          resources:
            requests: {cpu: "2", memory: 2Gi}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: mpao-data}   # ReadWriteMany: every pod writes objects/ into it
